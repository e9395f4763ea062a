# The framework's dispatch benchmarks, with tbb::flow (Debian's libtbb-dev) in the same program.
find_package(TBB REQUIRED)
cmpflow_add_benchmark(bench_framework SOURCES bench_framework.cpp LIBS cmpflow_framework TBB::tbb)
