# Primitives benchmarks: batch fits against per-demonstration solves, DMP integration.
cmpflow_add_benchmark(primitives_bench SOURCES primitives_bench.cpp LIBS cmpflow_primitives_lib)
target_include_directories(primitives_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../primitives)
