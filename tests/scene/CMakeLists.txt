# Unit tests of plugins/scene and of the scene types in plugins/common (camera, datasets).
foreach(t camera object_set sampler renderer planner dataset)
  cmpflow_add_test(scene_${t}_test SOURCES ${t}_test.cpp LIBS cmpflow_scene_lib LABELS scene)
endforeach()
