# cmpflow_add_plugin(NAME SOURCES a.cpp ... [LIBS target ...])  (installed with the SDK)
# Builds a cmpflow plugin outside cmpflow's tree: a MODULE library libcmpflow_NAME.so in
# ${CMPFLOW_PLUGIN_OUTPUT_DIR} (default ${CMAKE_BINARY_DIR}/lib/cmpflow, a directory to give
# `cmpflow --plugin-path` or $CMPFLOW_PLUGIN_PATH), linked to cmpflow::framework and LIBS (e.g.
# cmpflow::types), C++20, symbols hidden but the CMPFLOW_PLUGIN entry; `cmake --install`
# puts it in <prefix>/lib/cmpflow. NAME: letters, digits and '_' (it names the file).
function(cmpflow_add_plugin name)
  cmake_parse_arguments(P "" "" "SOURCES;LIBS" ${ARGN})
  if(NOT name MATCHES "^[A-Za-z0-9_]+$")
    message(FATAL_ERROR "cmpflow_add_plugin: NAME '${name}' may hold only letters, digits and '_'")
  endif()
  if(NOT P_SOURCES)
    message(FATAL_ERROR "cmpflow_add_plugin(${name}): no SOURCES given")
  endif()
  if(P_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "cmpflow_add_plugin(${name}): unexpected arguments ${P_UNPARSED_ARGUMENTS}"
                        " (expected SOURCES ... and LIBS ...)")
  endif()
  if(NOT CMPFLOW_PLUGIN_OUTPUT_DIR)
    set(CMPFLOW_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/lib/cmpflow)
  endif()
  add_library(cmpflow_${name} MODULE ${P_SOURCES})
  target_link_libraries(cmpflow_${name} PRIVATE cmpflow::framework ${P_LIBS})
  target_compile_features(cmpflow_${name} PRIVATE cxx_std_20)
  set_target_properties(cmpflow_${name} PROPERTIES
    PREFIX "lib" OUTPUT_NAME cmpflow_${name}
    LIBRARY_OUTPUT_DIRECTORY ${CMPFLOW_PLUGIN_OUTPUT_DIR}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  install(TARGETS cmpflow_${name} LIBRARY DESTINATION lib/cmpflow)
endfunction()
