# framework/: the generic typed dataflow-graph core (namespace cmpflow). Knows no domain.
file(GLOB framework_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cmpflow_framework SHARED ${framework_sources})
target_include_directories(cmpflow_framework PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_compile_features(cmpflow_framework PUBLIC cxx_std_20)
target_link_libraries(cmpflow_framework PRIVATE ${CMPFLOW_YAML_TARGET} ${CMAKE_DL_LIBS}
                      PUBLIC Threads::Threads)
target_compile_definitions(cmpflow_framework PRIVATE CMPFLOW_VERSION="${PROJECT_VERSION}")
cmpflow_warnings(cmpflow_framework)
