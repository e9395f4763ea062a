# Scene benchmarks (throughput of scenes + images + demonstrations).
cmpflow_add_benchmark(scene_benchmark SOURCES scene_benchmark.cpp LIBS cmpflow_scene_lib cmpflow_dataset)
add_dependencies(scene_benchmark cmpflow_scene cmpflow_common_types)
