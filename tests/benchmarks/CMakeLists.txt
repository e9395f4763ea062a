# Google Benchmark programs, one sub-folder per source folder (framework/, primitives/, ...).
file(GLOB cmpflow_bench_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT cmpflow_bench_dirs)
foreach(dir ${cmpflow_bench_dirs})
  if(EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
