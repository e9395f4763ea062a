# Unit tests of plugins/scene and of the scene types in plugins/common (camera, datasets).
foreach(t camera object_set random sampler renderer planner dataset)
  cmpflow_add_test(scene_${t}_test SOURCES ${t}_test.cpp LIBS cmpflow_scene_lib LABELS scene)
endforeach()
# The nodes through the built plugins: one at a time (nodes), and in a graph, in-process (graph).
if(TARGET cmpflow_scene)
  cmpflow_add_test(scene_nodes_test SOURCES nodes_test.cpp LIBS cmpflow_scene_lib LABELS scene)
  target_compile_definitions(scene_nodes_test PRIVATE
                             CMPFLOW_PLUGIN_DIR="${CMPFLOW_PLUGIN_OUTPUT_DIR}")
  cmpflow_add_test(scene_graph_test SOURCES graph_test.cpp LIBS cmpflow_common LABELS scene)
  foreach(t nodes graph)
    add_dependencies(scene_${t}_test cmpflow_scene cmpflow_common_types)
  endforeach()
endif()
