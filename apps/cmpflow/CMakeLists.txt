# The command line: cmpflow run | check | inspect | dot | schema | cache | new | export.
add_executable(cmpflow main.cpp cache_command.cpp export_command.cpp scaffold.cpp)
target_link_libraries(cmpflow PRIVATE cmpflow_framework)
target_compile_definitions(cmpflow PRIVATE CMPFLOW_VERSION="${PROJECT_VERSION}")
cmpflow_warnings(cmpflow)
