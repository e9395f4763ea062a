# The SDK: install into a temporary prefix, move it, build and run examples/out-of-tree-plugin
# against it (tests/sdk/install_test.sh). Needs the whole build (it installs what was built).
# Not in the sanitizer tree: its instrumented libraries need instrumented programs to link them.
if(CMPFLOW_SANITIZE)
  return()
endif()
add_test(NAME sdk_install_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(sdk_install_test PROPERTIES TIMEOUT 300 LABELS sdk)

# `cmpflow new plugin` from the moved install: the generated project builds, tests and runs.
add_test(NAME sdk_scaffold_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scaffold_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(sdk_scaffold_test PROPERTIES TIMEOUT 300 LABELS sdk)

# The Debian package: cpack -G DEB, its contents, an extracted copy run from a temporary root.
add_test(NAME sdk_deb_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deb_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
                 ${PROJECT_VERSION})
set_tests_properties(sdk_deb_test PROPERTIES TIMEOUT 300 LABELS sdk SKIP_RETURN_CODE 77)
