# cmpflow: Contextual Movement Primitives on a typed dataflow-graph framework.
cmake_minimum_required(VERSION 3.22)
project(cmpflow VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# The sanitizer tree (./run.sh test-sanitize): CMPFLOW_CORE_ONLY builds the framework, the CLI and
# its apps, plugins/common, the examples plugin and their tests only (not the torch, Bullet and OMPL
# plugins, too slow to build twice); CMPFLOW_SANITIZE adds ASan+UBSan and the libFuzzer harnesses
# of tests/fuzz (cmake/CmpflowSanitize.cmake).
option(CMPFLOW_CORE_ONLY "Build the framework, plugins/common and their tests only" OFF)
option(CMPFLOW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (clang)" OFF)
if(CMPFLOW_CORE_ONLY)
  set(CMPFLOW_BUILD_BENCHMARKS OFF)
endif()
# Runs over many processes (apps/c10d, docs/distributed.md): on PyTorch's c10d, not in the core tree.
if(CMPFLOW_CORE_ONLY)
  set(CMPFLOW_WITH_C10D OFF)
else()
  option(CMPFLOW_WITH_C10D "Build the c10d (Gloo) communicator for runs over many processes" ON)
endif()
option(CMPFLOW_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CMPFLOW_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

# Everything lands in one tree: bin/ for programs, lib/ for libraries and
# lib/cmpflow/ for plugin .so files, so the cmpflow binary finds its plugins at ../lib/cmpflow.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMPFLOW_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/lib/cmpflow)
set(CMAKE_BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")
# No path of the source or build tree in what is installed (docs/sdk.md): the RPATHs are replaced
# by $ORIGIN-relative ones on install, data is found relative to the framework library
# (cmpflow/data_dir.hpp), and builds with debug information or assertions map the tree away.
# (Release objects carry no source path: the project's code uses neither __FILE__ nor assert, and
# tests/sdk checks the installed files; the flag is not added there, so the Release build keeps
# its ccache entries.)
add_compile_options("$<$<CONFIG:Debug,RelWithDebInfo>:-ffile-prefix-map=${CMAKE_BINARY_DIR}=build>"
                    "$<$<CONFIG:Debug,RelWithDebInfo>:-ffile-prefix-map=${CMAKE_SOURCE_DIR}=.>")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(CmpflowDependencies)
include(CmpflowHelpers)
if(CMPFLOW_SANITIZE)
  include(CmpflowSanitize)
endif()

add_subdirectory(framework)
add_subdirectory(apps)

# Plugins: plugins/common first (the shared domain types), then every other folder with a CMakeLists
# (with CMPFLOW_CORE_ONLY: the domain-free examples plugin only).
add_subdirectory(plugins/common)
file(GLOB cmpflow_plugin_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/plugins/*)
list(SORT cmpflow_plugin_dirs)
foreach(dir ${cmpflow_plugin_dirs})
  get_filename_component(name ${dir} NAME)
  if(CMPFLOW_CORE_ONLY AND NOT name STREQUAL "examples")
    continue()
  endif()
  if(NOT name STREQUAL "common" AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

include(CmpflowInstall)
include(CmpflowPackage)

# Programs that draw the docs' pictures (built, never run as tests; they need the domain plugins).
if(NOT CMPFLOW_CORE_ONLY)
  add_subdirectory(tools)
endif()

if(CMPFLOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
