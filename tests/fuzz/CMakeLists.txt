# libFuzzer harnesses (built in the sanitizer tree: CMPFLOW_SANITIZE with clang and libfuzzer-14-dev,
# see cmake/CmpflowSanitize.cmake). Each is a program in bin/fuzz/ and a CTest `fuzz:<name>` that
# runs it for CMPFLOW_FUZZ_SECONDS on a scratch copy of its seeds (the committed corpus/<name>/ and
# the seeds the harness writes from the project's own writers), so the source tree is not written.
# A longer run by hand: build-sanitize/bin/fuzz/<name> DIR [corpus/<name>] -max_total_time=900.
if(NOT CMPFLOW_FUZZ)
  return()
endif()
set(CMPFLOW_FUZZ_SECONDS 12 CACHE STRING "Seconds each fuzzer runs under CTest")
set(fuzz_scratch ${CMAKE_BINARY_DIR}/fuzz)

function(cmpflow_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS;SEEDS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)  # tests/support/
  target_compile_definitions(${name} PRIVATE CMPFLOW_FUZZ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin/fuzz)
  cmpflow_warnings(${name})
  add_test(NAME fuzz:${name} COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:${name}>
    -DSCRATCH=${fuzz_scratch}/${name} -DSECONDS=${CMPFLOW_FUZZ_SECONDS}
    "-DSEEDS=${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name};${F_SEEDS}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
  math(EXPR timeout "${CMPFLOW_FUZZ_SECONDS} * 4 + 60")
  set_tests_properties(fuzz:${name} PROPERTIES LABELS fuzz TIMEOUT ${timeout})
endfunction()

# (a) graph text -> load, --set, resolve, print: `cmpflow check` against the test plugin's and
# the core tree's plugins' node types; seeds: graphs/ and graphs of the test plugin's types.
cmpflow_add_fuzzer(graph_fuzz SOURCES graph_fuzz.cpp LIBS cmpflow_framework
                   SEEDS ${CMAKE_SOURCE_DIR}/graphs)
target_compile_definitions(graph_fuzz PRIVATE
  CMPFLOW_FUZZ_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/plugins/good"
  CMPFLOW_FUZZ_PLUGIN_DIR="${CMPFLOW_PLUGIN_OUTPUT_DIR}")
add_dependencies(graph_fuzz cmpflow_test_plugin cmpflow_common_types)
if(TARGET cmpflow_examples)
  add_dependencies(graph_fuzz cmpflow_examples)
endif()

# (b) a cache entry directory (meta.yaml, out_*.bin) -> the cache's read_entry (internal API).
cmpflow_add_fuzzer(cache_entry_fuzz SOURCES cache_entry_fuzz.cpp
                   LIBS cmpflow_framework cmpflow_types cmpflow_dataset cmpflow_report
                        ${CMPFLOW_YAML_TARGET})
target_include_directories(cache_entry_fuzz PRIVATE ${CMAKE_SOURCE_DIR}/framework/src)

# (c) a valid dataset with fuzzed integers, floats, shapes and members -> the dataset reader.
cmpflow_add_fuzzer(dataset_fuzz SOURCES dataset_fuzz.cpp LIBS cmpflow_dataset cmpflow_hdf5)

# (d) bytes -> InArchive, the Eigen/cv::Mat readers and every registered type's loader.
cmpflow_add_fuzzer(archive_fuzz SOURCES archive_fuzz.cpp
                   LIBS cmpflow_framework cmpflow_types cmpflow_report)
