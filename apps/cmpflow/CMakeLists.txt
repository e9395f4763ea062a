# The command line: cmpflow run | check | inspect | dot | schema | cache | new | export | launch.
add_executable(cmpflow main.cpp cli.cpp run_command.cpp cache_command.cpp export_command.cpp scaffold.cpp dist_run.cpp
                       launch.cpp)
target_link_libraries(cmpflow PRIVATE cmpflow_framework cmpflow_dist_settings ${CMAKE_DL_LIBS})
if(CMPFLOW_WITH_C10D)
  # Loaded with dlopen by runs over many ranks only (no libtorch in any other command's start).
  add_dependencies(cmpflow cmpflow_c10d)
  target_compile_definitions(cmpflow PRIVATE CMPFLOW_HAVE_C10D)
endif()
target_compile_definitions(cmpflow PRIVATE CMPFLOW_VERSION="${PROJECT_VERSION}")
cmpflow_warnings(cmpflow)
