# IK (against KDL, used here only as the baseline) and simulation speed.
find_package(orocos_kdl QUIET)
if(orocos_kdl_FOUND)
  cmpflow_add_benchmark(baxter_ik_benchmark SOURCES ik_benchmark.cpp
                        LIBS cmpflow_baxter_lib ${orocos_kdl_LIBRARIES})
  target_include_directories(baxter_ik_benchmark SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
else()
  message(STATUS "orocos_kdl not found: baxter_ik_benchmark not built (apt install liborocos-kdl-dev)")
endif()

# The top-down reachability map of docs/baxter.md (a measurement program, not a timing benchmark).
add_executable(baxter_reach_map reach_map.cpp)
target_link_libraries(baxter_reach_map PRIVATE cmpflow_baxter_lib opencv_core opencv_imgproc
                      opencv_imgcodecs)
target_include_directories(baxter_reach_map SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
cmpflow_warnings(baxter_reach_map)

cmpflow_add_benchmark(baxter_sim_benchmark SOURCES sim_benchmark.cpp LIBS cmpflow_baxter_lib)

# The episode pictures of docs/baxter.md (docs/img/baxter_{success,wrong,unfeasible}.png).
add_executable(baxter_episode_pictures episode_pictures.cpp)
target_link_libraries(baxter_episode_pictures PRIVATE cmpflow_baxter_lib)
cmpflow_warnings(baxter_episode_pictures)
