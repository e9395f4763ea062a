# Tests of plugins/baxter's library (no framework runtime needed).
cmpflow_add_test(baxter_model_test SOURCES model_test.cpp LIBS cmpflow_baxter_lib)
cmpflow_add_test(baxter_kinematics_test SOURCES kinematics_test.cpp LIBS cmpflow_baxter_lib)
cmpflow_add_test(baxter_ik_test SOURCES ik_test.cpp LIBS cmpflow_baxter_lib)
cmpflow_add_test(baxter_reach_test SOURCES reach_test.cpp LIBS cmpflow_baxter_lib)
cmpflow_add_test(baxter_world_test SOURCES world_test.cpp LIBS cmpflow_baxter_lib)
cmpflow_add_test(baxter_execute_test SOURCES execute_test.cpp LIBS cmpflow_baxter_lib)
# The node in a graph with the scene plugin's sampler and planner, through the built plugins.
if(TARGET cmpflow_baxter AND TARGET cmpflow_scene)
  cmpflow_add_test(baxter_graph_test SOURCES graph_test.cpp LIBS cmpflow_common)
  add_dependencies(baxter_graph_test cmpflow_baxter cmpflow_scene cmpflow_common_types)
endif()
cmpflow_add_test(baxter_policy_test SOURCES policy_test.cpp LIBS cmpflow_baxter_lib)
cmpflow_add_test(baxter_render_test SOURCES render_test.cpp LIBS cmpflow_baxter_lib)
