# `cmake --install build --prefix P`: the SDK layout (docs/sdk.md).
#   P/bin/                  cmpflow and the analysis programs
#   P/lib/                  the framework and the common libraries
#   P/lib/cmpflow/          the plugins
#   P/include/cmpflow/      the public headers of the framework and of the common libraries
#   P/share/cmpflow/        data: urdf/, objects/, graphs/, graph.schema.json
#   P/lib/cmake/cmpflow/    find_package(cmpflow): targets cmpflow::framework, ::types, ::dataset,
#                           ::report, ::policy, ::cmpflow (the program) and cmpflow_add_plugin()
#   P/lib/pkgconfig/cmpflow.pc
#   P/lib/python3/dist-packages/cmpflow/   the Python package (python/, docs/python.md)
# Every path is relative to P (RPATHs are $ORIGIN-based, the config and the .pc compute P from
# their own place), so a moved or copied prefix keeps working.
include(CMakePackageConfigHelpers)

set(CMPFLOW_INSTALL_CMAKEDIR lib/cmake/cmpflow)

# The libraries plugins link, exported as cmpflow::<name>.
set(cmpflow_exported_libs cmpflow_framework cmpflow_types cmpflow_dataset cmpflow_report
    cmpflow_policy)
foreach(lib ${cmpflow_exported_libs})
  string(REPLACE "cmpflow_" "" export_name ${lib})
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${export_name})
  get_target_property(type ${lib} TYPE)
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    set_target_properties(${lib} PROPERTIES INSTALL_RPATH "$ORIGIN")
  endif()
endforeach()
set_target_properties(cmpflow PROPERTIES EXPORT_NAME cmpflow)
set(cmpflow_programs cmpflow cll_paired weight_variance)
set_target_properties(${cmpflow_programs} PROPERTIES INSTALL_RPATH "$ORIGIN/../lib")

install(TARGETS ${cmpflow_exported_libs} cmpflow EXPORT cmpflowTargets
        LIBRARY DESTINATION lib
        RUNTIME DESTINATION bin
        INCLUDES DESTINATION include)
install(TARGETS cll_paired weight_variance RUNTIME DESTINATION bin)
# Libraries the stock plugins link but plugin authors do not build against (not exported, headers
# not installed): installed beside the others so the plugins load.
set_target_properties(cmpflow_draw PROPERTIES INSTALL_RPATH "$ORIGIN")
install(TARGETS cmpflow_draw LIBRARY DESTINATION lib)
if(TARGET cmpflow_learning_lib)  # the learning and sampling plugins share it (its network lock)
  install(TARGETS cmpflow_learning_lib LIBRARY DESTINATION lib)
endif()

# Public headers: include/cmpflow/*.hpp (framework), include/cmpflow/{types,dataset,report,policy}.
foreach(dir framework/include plugins/common/types/include plugins/common/dataset/include
        plugins/common/report/include plugins/common/policy/include)
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/${dir}/cmpflow DESTINATION include
          FILES_MATCHING PATTERN "*.hpp")
endforeach()

install(EXPORT cmpflowTargets NAMESPACE cmpflow:: DESTINATION ${CMPFLOW_INSTALL_CMAKEDIR})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/cmpflowConfig.cmake.in
  ${CMAKE_BINARY_DIR}/cmake/cmpflowConfig.cmake INSTALL_DESTINATION ${CMPFLOW_INSTALL_CMAKEDIR})
# 0.x: a new minor may break plugins, so only the same major.minor is compatible.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/cmpflowConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/cmpflowConfig.cmake
              ${CMAKE_BINARY_DIR}/cmake/cmpflowConfigVersion.cmake
              ${CMAKE_SOURCE_DIR}/cmake/cmpflowPlugin.cmake
        DESTINATION ${CMPFLOW_INSTALL_CMAKEDIR})

configure_file(${CMAKE_SOURCE_DIR}/cmake/cmpflow.pc.in ${CMAKE_BINARY_DIR}/cmake/cmpflow.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/cmake/cmpflow.pc DESTINATION lib/pkgconfig)

# Stock graphs and the schema (the plugins' data: cmpflow_add_data in their CMakeLists).
cmpflow_add_data(graphs DIRECTORY ${CMAKE_SOURCE_DIR}/graphs)
cmpflow_add_data(graph.schema.json FILE ${CMAKE_SOURCE_DIR}/schemas/graph.schema.json)
# The stock graphs' first line points editors at ../schemas/graph.schema.json (from graphs/; one
# more ../ from its subfolders): the same file there, so the installed graphs' link holds too.
cmpflow_add_data(schemas DIRECTORY ${CMAKE_SOURCE_DIR}/schemas)

# The pure-Python package, where Debian's python3 looks under a prefix (PYTHONPATH for another P).
install(DIRECTORY ${CMAKE_SOURCE_DIR}/python/cmpflow DESTINATION lib/python3/dist-packages
        PATTERN __pycache__ EXCLUDE)
