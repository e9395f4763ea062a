# A cmpflow plugin outside cmpflow's tree, built against an installed cmpflow:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/opt/cmpflow && cmake --build build && ctest --test-dir build
cmake_minimum_required(VERSION 3.22)
project(cmpflow_histogram VERSION 1.0.0 LANGUAGES CXX)

find_package(cmpflow 0.2 REQUIRED)  # cmpflow::framework, cmpflow_add_plugin, cmpflow_EXECUTABLE

# build/lib/cmpflow/libcmpflow_histogram.so: give `cmpflow --plugin-path build/lib/cmpflow`.
cmpflow_add_plugin(histogram SOURCES src/histogram.cpp)

enable_testing()
find_package(GTest REQUIRED)
add_executable(histogram_test tests/histogram_test.cpp)
target_link_libraries(histogram_test PRIVATE cmpflow::framework GTest::gtest_main)
add_dependencies(histogram_test cmpflow_histogram)
target_compile_definitions(histogram_test PRIVATE
  HISTOGRAM_PLUGIN="$<TARGET_FILE:cmpflow_histogram>")
add_test(NAME histogram_test COMMAND histogram_test)

# The graph, run by the installed cmpflow with this plugin: it extends a stock graph by name.
add_test(NAME histogram_graph
  COMMAND ${cmpflow_EXECUTABLE} run ${CMAKE_CURRENT_SOURCE_DIR}/graphs/histogram.yaml
          --plugin-path $<TARGET_FILE_DIR:cmpflow_histogram> --threads 2 --quiet
          --out ${CMAKE_CURRENT_BINARY_DIR}/run --cache ${CMAKE_CURRENT_BINARY_DIR}/cache)
