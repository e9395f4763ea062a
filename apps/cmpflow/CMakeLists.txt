# The command line: cmpflow run | check | inspect | dot | schema | cache | new | launch.
add_executable(cmpflow main.cpp cache_command.cpp scaffold.cpp dist_run.cpp launch.cpp)
target_link_libraries(cmpflow PRIVATE cmpflow_framework cmpflow_dist_settings)
if(CMPFLOW_WITH_C10D)
  target_link_libraries(cmpflow PRIVATE cmpflow_c10d)
  target_compile_definitions(cmpflow PRIVATE CMPFLOW_HAVE_C10D)
endif()
target_compile_definitions(cmpflow PRIVATE CMPFLOW_VERSION="${PROJECT_VERSION}")
cmpflow_warnings(cmpflow)
