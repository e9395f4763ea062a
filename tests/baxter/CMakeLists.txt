# Tests of plugins/baxter's library (no framework runtime needed).
if(CMPFLOW_CORE_ONLY)  # the domain plugins are not part of a core-only tree
  return()
endif()
cmpflow_add_test(baxter_model_test SOURCES model_test.cpp LIBS cmpflow_baxter_lib)
cmpflow_add_test(baxter_kinematics_test SOURCES kinematics_test.cpp LIBS cmpflow_baxter_lib)
cmpflow_add_test(baxter_ik_test SOURCES ik_test.cpp LIBS cmpflow_baxter_lib)
cmpflow_add_test(baxter_reach_test SOURCES reach_test.cpp LIBS cmpflow_baxter_lib)
cmpflow_add_test(baxter_world_test SOURCES world_test.cpp LIBS cmpflow_baxter_lib)
cmpflow_add_test(baxter_execute_test SOURCES execute_test.cpp LIBS cmpflow_baxter_lib)
# The node in a graph with the scene plugin's sampler and planner, through the built plugins.
if(TARGET cmpflow_baxter AND TARGET cmpflow_scene)
  cmpflow_add_test(baxter_graph_test SOURCES graph_test.cpp LIBS cmpflow_types cmpflow_baxter_lib)
  add_dependencies(baxter_graph_test cmpflow_baxter cmpflow_scene cmpflow_common_types)
  if(TARGET cmpflow_primitives)
    add_dependencies(baxter_graph_test cmpflow_primitives)
  endif()
endif()
cmpflow_add_test(baxter_policy_test SOURCES policy_test.cpp LIBS cmpflow_baxter_lib)
cmpflow_add_test(baxter_render_test SOURCES render_test.cpp LIBS cmpflow_baxter_lib)
cmpflow_add_test(baxter_video_test SOURCES video_test.cpp LIBS cmpflow_baxter_lib)
# The plugin's nodes one at a time (cmpflow::testkit::NodeRun), loaded from the build tree.
if(TARGET cmpflow_baxter)
  cmpflow_add_test(baxter_node_test SOURCES node_test.cpp LIBS cmpflow_types cmpflow_baxter_lib)
  target_compile_definitions(baxter_node_test PRIVATE
                             CMPFLOW_PLUGIN_DIR="${CMPFLOW_PLUGIN_OUTPUT_DIR}")
  add_dependencies(baxter_node_test cmpflow_baxter cmpflow_common_types)
endif()
