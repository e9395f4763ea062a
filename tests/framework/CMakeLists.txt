# Framework tests: an in-process test plugin, plugins the loader must refuse, and gtest suites.
set(test_plugin_root ${CMAKE_BINARY_DIR}/tests/plugins)

add_library(cmpflow_test_plugin MODULE fixture_plugin.cpp)
target_link_libraries(cmpflow_test_plugin PRIVATE cmpflow_framework)
set_target_properties(cmpflow_test_plugin PROPERTIES PREFIX "lib" OUTPUT_NAME cmpflow_test
  LIBRARY_OUTPUT_DIRECTORY ${test_plugin_root}/good CXX_VISIBILITY_PRESET hidden)
cmpflow_warnings(cmpflow_test_plugin)

foreach(bad BAD_ABI NO_ENTRY DUPLICATE OTHER_STDLIB OTHER_COMPILER)
  string(TOLOWER ${bad} dir)
  add_library(cmpflow_test_${dir} MODULE bad_plugins.cpp)
  target_link_libraries(cmpflow_test_${dir} PRIVATE cmpflow_framework)
  target_compile_definitions(cmpflow_test_${dir} PRIVATE CMPFLOW_TEST_${bad})
  set_target_properties(cmpflow_test_${dir} PROPERTIES PREFIX "lib" OUTPUT_NAME cmpflow_${dir}
    LIBRARY_OUTPUT_DIRECTORY ${test_plugin_root}/${dir} CXX_VISIBILITY_PRESET hidden)
  cmpflow_warnings(cmpflow_test_${dir})
endforeach()

cmpflow_add_test(framework_tests
  SOURCES validation_test.cpp overlays_test.cpp plugins_test.cpp executor_test.cpp cache_test.cpp
          cli_test.cpp options_test.cpp atomic_file_test.cpp include_test.cpp
          yaml_out_test.cpp hardening_test.cpp cache_admin_test.cpp threads_test.cpp hash_test.cpp
          graph_path_test.cpp dist_executor_test.cpp git_revision_test.cpp
  LIBS cmpflow_framework ${CMPFLOW_YAML_TARGET}
  TIMEOUT 600)  # ~3 min idle; its CLI tests start cmpflow often and slow down most under load
# yaml_out_test reads the framework's internal YAML writer, threads_test its core budget,
# hash_test its SHA-256 compression functions.
target_include_directories(framework_tests PRIVATE ${CMAKE_SOURCE_DIR}/framework/src)
target_compile_definitions(framework_tests PRIVATE
  CMPFLOW_TEST_PLUGIN_ROOT="${test_plugin_root}"
  CMPFLOW_BINARY="$<TARGET_FILE:cmpflow>"
  CMPFLOW_SOURCE_ROOT="${CMAKE_SOURCE_DIR}"
  CMPFLOW_BUILD_TREE="${CMAKE_BINARY_DIR}")
add_dependencies(framework_tests cmpflow_test_plugin cmpflow_test_bad_abi cmpflow_test_no_entry
  cmpflow_test_duplicate cmpflow_test_other_stdlib cmpflow_test_other_compiler cmpflow)

# The compiler rule, for real: the README's plugin example compiled by clang++ (against libstdc++)
# while the framework was built by the project's compiler (g++ in the Release tree) loads and runs.
# (Only where the project's compiler is g++: the sanitizer tree is clang already.)
find_program(CMPFLOW_CLANGXX NAMES clang++ clang++-14)
if(CMPFLOW_CLANGXX AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(clang_plugin ${test_plugin_root}/clang/libcmpflow_hello_clang.so)
  add_custom_command(OUTPUT ${clang_plugin}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${test_plugin_root}/clang
    COMMAND ${CMPFLOW_CLANGXX} -std=c++20 -O1 -fPIC -shared -fvisibility=hidden
            -I${CMAKE_SOURCE_DIR}/framework/include
            ${CMAKE_SOURCE_DIR}/docs/examples/hello/hello.cpp
            $<TARGET_FILE:cmpflow_framework> -o ${clang_plugin}
    DEPENDS ${CMAKE_SOURCE_DIR}/docs/examples/hello/hello.cpp cmpflow_framework
    COMMENT "the hello plugin built by clang++" VERBATIM)
  add_custom_target(cmpflow_test_clang_plugin ALL DEPENDS ${clang_plugin})
  add_dependencies(framework_tests cmpflow_test_clang_plugin)
  target_compile_definitions(framework_tests PRIVATE CMPFLOW_TEST_CLANG_PLUGIN="${clang_plugin}")
endif()

# The committed JSON Schema must be what `cmpflow schema` prints with every plugin loaded (not in a
# CMPFLOW_CORE_ONLY tree, which lacks the domain plugins; there only graphs/examples are checked).
if(NOT CMPFLOW_CORE_ONLY)
  add_test(NAME schema_is_fresh COMMAND ${CMAKE_COMMAND}
    -DCMPFLOW=$<TARGET_FILE:cmpflow> -DSCHEMA=${CMAKE_SOURCE_DIR}/schemas/graph.schema.json
    -DOUT=${CMAKE_BINARY_DIR}/graph.schema.json -P ${CMAKE_CURRENT_SOURCE_DIR}/check_schema.cmake)
  add_test(NAME schema_plugin_path COMMAND ${CMAKE_COMMAND}
    -DCMPFLOW=$<TARGET_FILE:cmpflow> -DPLUGIN_DIR=${test_plugin_root}/good
    -DSCHEMA=${CMAKE_SOURCE_DIR}/schemas/graph.schema.json
    -DOUT=${CMAKE_BINARY_DIR}/graph-with-test-plugin.schema.json
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_schema_plugin_path.cmake)
endif()

# The committed schema as an editor's YAML language server reads it (draft-07): every graph in graphs/
# validates and names the schema on its first line; the fixtures in schema/ (a ${arg} for an int
# param, an overlay node without a type) validate and the broken ones (an unknown param, a wrong
# kind of value, an unknown type) do not. Skipped when python3-jsonschema is missing.
find_program(CMPFLOW_PYTHON3 NAMES python3)
if(CMPFLOW_PYTHON3)
  add_test(NAME schema_validates_graphs COMMAND ${CMPFLOW_PYTHON3}
    ${CMAKE_CURRENT_SOURCE_DIR}/schema/validate_graphs.py ${CMAKE_SOURCE_DIR}/schemas/graph.schema.json
    ${CMAKE_SOURCE_DIR}/graphs ${CMAKE_CURRENT_SOURCE_DIR}/schema)
  set_tests_properties(schema_validates_graphs PROPERTIES SKIP_RETURN_CODE 77)
endif()

# Every graph in graphs/ must pass `cmpflow check` (fragments, the files without a `name:` that
# graphs `include`, are checked through the graphs that include them).
file(GLOB_RECURSE cmpflow_graph_files CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/graphs/*.yaml)
foreach(g ${cmpflow_graph_files})
  file(STRINGS ${g} named REGEX "^name:")
  if(NOT named)
    continue()
  endif()
  file(RELATIVE_PATH rel ${CMAKE_SOURCE_DIR} ${g})
  if(CMPFLOW_CORE_ONLY AND NOT rel MATCHES "^graphs/examples/")
    continue()
  endif()
  add_test(NAME "check:${rel}" COMMAND cmpflow check ${g})
endforeach()

# The README's plugin example must build and run as shown.
add_library(cmpflow_hello_example MODULE ${CMAKE_SOURCE_DIR}/docs/examples/hello/hello.cpp)
target_link_libraries(cmpflow_hello_example PRIVATE cmpflow_framework)
set_target_properties(cmpflow_hello_example PROPERTIES PREFIX "lib" OUTPUT_NAME cmpflow_hello
  LIBRARY_OUTPUT_DIRECTORY ${test_plugin_root}/hello CXX_VISIBILITY_PRESET hidden)
cmpflow_warnings(cmpflow_hello_example)
add_dependencies(framework_tests cmpflow_hello_example)
