# IK (against KDL, used here only as the baseline) and simulation speed.
find_package(orocos_kdl QUIET)
if(orocos_kdl_FOUND)
  cmpflow_add_benchmark(baxter_ik_benchmark SOURCES ik_benchmark.cpp
                        LIBS cmpflow_baxter_lib ${orocos_kdl_LIBRARIES})
  target_include_directories(baxter_ik_benchmark SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
else()
  message(STATUS "orocos_kdl not found: baxter_ik_benchmark not built (apt install liborocos-kdl-dev)")
endif()


cmpflow_add_benchmark(baxter_sim_benchmark SOURCES sim_benchmark.cpp LIBS cmpflow_baxter_lib)
