# Unit tests of plugins/scene and of the scene types in plugins/common (camera, datasets).
foreach(t camera object_set sampler renderer planner dataset)
  cmpflow_add_test(scene_${t}_test SOURCES ${t}_test.cpp LIBS cmpflow_scene_lib LABELS scene)
endforeach()
# The nodes in a graph, in-process, through the built plugins.
if(TARGET cmpflow_scene)
  cmpflow_add_test(scene_graph_test SOURCES graph_test.cpp LIBS cmpflow_common LABELS scene)
  add_dependencies(scene_graph_test cmpflow_scene cmpflow_common_types)
endif()
