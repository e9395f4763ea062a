# cmpflow: Contextual Movement Primitives on a typed dataflow-graph framework.
cmake_minimum_required(VERSION 3.22)
project(cmpflow VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(CMPFLOW_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CMPFLOW_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

# Everything lands in one tree: bin/ for programs, lib/ for libraries and
# lib/cmpflow/ for plugin .so files, so the cmpflow binary finds its plugins at ../lib/cmpflow.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMPFLOW_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/lib/cmpflow)
set(CMAKE_BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(CmpflowDependencies)
include(CmpflowHelpers)

add_subdirectory(framework)
add_subdirectory(apps)

# Plugins: plugins/common first (the shared domain types), then every other folder with a CMakeLists.
add_subdirectory(plugins/common)
file(GLOB cmpflow_plugin_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/plugins/*)
list(SORT cmpflow_plugin_dirs)
foreach(dir ${cmpflow_plugin_dirs})
  get_filename_component(name ${dir} NAME)
  if(NOT name STREQUAL "common" AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# Programs that draw the docs' pictures (built, never run as tests).
add_subdirectory(tools)

if(CMPFLOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
