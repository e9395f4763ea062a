# Unit tests of plugins/scene, of the camera (cmpflow_types) and of datasets made by the scene
# library (written and read by cmpflow_dataset).
if(CMPFLOW_CORE_ONLY)  # the domain plugins are not part of a core-only tree
  return()
endif()
foreach(t camera object_set random sampler planner)
  cmpflow_add_test(scene_${t}_test SOURCES ${t}_test.cpp LIBS cmpflow_scene_lib LABELS scene)
endforeach()
foreach(t renderer crop dataset)
  cmpflow_add_test(scene_${t}_test SOURCES ${t}_test.cpp LIBS cmpflow_scene_lib cmpflow_dataset
                   LABELS scene)
endforeach()
# dataset_test reads the files back with HDF5 itself (h5py's view of the layout).
target_link_libraries(scene_dataset_test PRIVATE cmpflow_hdf5)
# The nodes through the built plugins: one at a time (nodes), and in a graph, in-process (graph).
if(TARGET cmpflow_scene)
  cmpflow_add_test(scene_nodes_test SOURCES nodes_test.cpp LIBS cmpflow_scene_lib cmpflow_dataset
                   LABELS scene)
  target_compile_definitions(scene_nodes_test PRIVATE
                             CMPFLOW_PLUGIN_DIR="${CMPFLOW_PLUGIN_OUTPUT_DIR}")
  cmpflow_add_test(scene_graph_test SOURCES graph_test.cpp LIBS cmpflow_dataset LABELS scene)
  foreach(t nodes graph)
    add_dependencies(scene_${t}_test cmpflow_scene cmpflow_common_types)
  endforeach()
endif()
