# One folder of tests per source folder; tests/benchmarks holds the Google Benchmark programs.
file(GLOB cmpflow_test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT cmpflow_test_dirs)
foreach(dir ${cmpflow_test_dirs})
  get_filename_component(name ${dir} NAME)
  if(EXISTS ${dir}/CMakeLists.txt AND NOT name STREQUAL "benchmarks")
    add_subdirectory(${dir})
  endif()
endforeach()
if(CMPFLOW_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# No function over 80 lines outside tools/function-size-exceptions.txt (clang-tidy's
# readability-function-size over the project's own sources; run.sh installs clang-tidy).
# Not in a CMPFLOW_CORE_ONLY tree: the full tree runs it over every source.
find_program(CMPFLOW_CLANG_TIDY clang-tidy)
if(CMPFLOW_CORE_ONLY)
elseif(CMPFLOW_CLANG_TIDY)
  add_test(NAME function_size COMMAND ${CMAKE_SOURCE_DIR}/tools/function-size.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(function_size PROPERTIES TIMEOUT 1500 LABELS lint)
else()
  message(WARNING "clang-tidy not found: the function_size test is not registered")
endif()
