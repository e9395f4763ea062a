# plugins/scene: scene synthesis, camera and rendering, object sets, OMPL demonstrations.
# cmpflow_scene_lib is the plain library (tested on its own); the scene plugin adds the nodes.
add_library(cmpflow_scene_lib STATIC
  src/object_set.cpp
  src/reachability.cpp
  src/footprint.cpp
  src/sampler.cpp
  src/renderer.cpp
  src/planner.cpp)
set_target_properties(cmpflow_scene_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(cmpflow_scene_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpflow_scene_lib PUBLIC cmpflow_types PkgConfig::OMPL ${OpenCV_LIBS}
                      ${CMPFLOW_YAML_TARGET})
# Object sets are data: share/cmpflow/objects (installed from objects/; the build tree links it).
cmpflow_add_data(objects DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/objects)
cmpflow_warnings(cmpflow_scene_lib)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/nodes.cpp)
  cmpflow_add_plugin(scene SOURCES src/nodes.cpp src/crop_nodes.cpp LIBS cmpflow_scene_lib cmpflow_dataset)
endif()
