# Helpers every folder uses, so that a plugin's or a test's CMakeLists is a few lines.

# Warnings are errors on the project's own code (third-party headers come in as SYSTEM).
# -Wno-restrict: GCC 12 reports false positives inside std::string's operator+ at -O2/-O3
# (GCC bug 105329), which would otherwise fail every file that concatenates strings.
# The sanitizer tree (CMPFLOW_SANITIZE, clang) keeps the warnings but not -Werror: it checks memory
# and undefined behaviour; the warnings are GCC's job in the main tree, and instrumented builds warn
# falsely (GCC's -Wmaybe-uninitialized, -Wstringop-overflow under ASan).
function(cmpflow_warnings target)
  if(CMPFLOW_SANITIZE)
    target_compile_options(${target} PRIVATE -Wall -Wextra)
  else()
    target_compile_options(${target} PRIVATE -Wall -Wextra -Werror -Wno-restrict)
  endif()
endfunction()

# cmpflow_add_plugin(NAME SOURCES a.cpp b.cpp LIBS x y)
# Builds plugins/NAME as ${CMAKE_BINARY_DIR}/lib/cmpflow/libcmpflow_NAME.so, linked to the framework;
# installed in <prefix>/lib/cmpflow. (Plugins outside the tree use the installed
# cmake/cmpflowPlugin.cmake, the same function on cmpflow::framework.)
function(cmpflow_add_plugin name)
  cmake_parse_arguments(P "" "" "SOURCES;LIBS" ${ARGN})
  add_library(cmpflow_${name} MODULE ${P_SOURCES})
  target_link_libraries(cmpflow_${name} PRIVATE cmpflow_framework ${P_LIBS})
  set_target_properties(cmpflow_${name} PROPERTIES
    PREFIX "lib" OUTPUT_NAME cmpflow_${name}
    LIBRARY_OUTPUT_DIRECTORY ${CMPFLOW_PLUGIN_OUTPUT_DIR}
    CXX_VISIBILITY_PRESET hidden
    INSTALL_RPATH "$ORIGIN/..")
  cmpflow_warnings(cmpflow_${name})
  install(TARGETS cmpflow_${name} LIBRARY DESTINATION lib/cmpflow)
endfunction()

# cmpflow_add_data(NAME DIRECTORY dir | FILE file)
# Data the programs and plugins read at run time, found through cmpflow/data_dir.hpp: installed as
# <prefix>/share/cmpflow/NAME, and linked (a symbolic link to the source) as
# ${CMAKE_BINARY_DIR}/share/cmpflow/NAME, so the build tree has the installed layout.
function(cmpflow_add_data name)
  cmake_parse_arguments(D "" "DIRECTORY;FILE" "" ${ARGN})
  set(share ${CMAKE_BINARY_DIR}/share/cmpflow)
  file(MAKE_DIRECTORY ${share})
  if(D_DIRECTORY)
    file(CREATE_LINK ${D_DIRECTORY} ${share}/${name} SYMBOLIC)
    install(DIRECTORY ${D_DIRECTORY}/ DESTINATION share/cmpflow/${name})
  elseif(D_FILE)
    file(CREATE_LINK ${D_FILE} ${share}/${name} SYMBOLIC)
    install(FILES ${D_FILE} DESTINATION share/cmpflow RENAME ${name})
  else()
    message(FATAL_ERROR "cmpflow_add_data(${name}): give DIRECTORY or FILE")
  endif()
endfunction()

# cmpflow_add_test(NAME SOURCES a.cpp LIBS x y [LABELS l])
function(cmpflow_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gmock GTest::gtest GTest::gtest_main ${T_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)  # tests/support/
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  cmpflow_warnings(${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT}
    ENVIRONMENT "CMPFLOW_SOURCE_DIR=${CMAKE_SOURCE_DIR};CMPFLOW_BUILD_DIR=${CMAKE_BINARY_DIR}")
  if(T_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()

# cmpflow_add_benchmark(NAME SOURCES a.cpp LIBS x y): Google Benchmark program in bin/.
function(cmpflow_add_benchmark name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE benchmark::benchmark ${B_LIBS})
  cmpflow_warnings(${name})
endfunction()
