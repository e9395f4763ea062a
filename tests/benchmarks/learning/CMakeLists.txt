# Learning benchmarks: training throughput and GFLOP/s vs the GEMM peak, inference latency.
if(TARGET cmpflow_learning_lib)
  cmpflow_add_benchmark(learning_benchmark SOURCES learning_benchmark.cpp LIBS cmpflow_learning_lib)
endif()
if(TARGET cmpflow_learning_lib)
  # One training on synthetic data as a JSON line (train_vs_peer.sh, the equivalence check).
  add_executable(train_steps train_steps.cpp)
  target_link_libraries(train_steps PRIVATE cmpflow_learning_lib)
  cmpflow_warnings(train_steps)
endif()
if(TARGET cmpflow_learning_lib)
  # The time of evaluate_cll (learning.EvaluateCLL) at the Table 2 shape, S = 100, N = 5000.
  add_executable(cll_time cll_time.cpp)
  target_link_libraries(cll_time PRIVATE cmpflow_learning_lib)
  cmpflow_warnings(cll_time)
endif()
