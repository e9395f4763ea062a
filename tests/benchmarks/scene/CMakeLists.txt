# Scene benchmarks (throughput of scenes + images + demonstrations) and the docs' contact sheet.
cmpflow_add_benchmark(scene_benchmark SOURCES scene_benchmark.cpp LIBS cmpflow_scene_lib)
add_dependencies(scene_benchmark cmpflow_scene cmpflow_common_types)
add_executable(scene_contact_sheet contact_sheet.cpp)
target_link_libraries(scene_contact_sheet PRIVATE cmpflow_scene_lib)
cmpflow_warnings(scene_contact_sheet)
