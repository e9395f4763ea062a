# Learning benchmarks: training throughput and GFLOP/s vs the GEMM peak, inference latency.
if(TARGET cmpflow_learning_lib)
  cmpflow_add_benchmark(learning_benchmark SOURCES learning_benchmark.cpp LIBS cmpflow_learning_lib)
endif()
