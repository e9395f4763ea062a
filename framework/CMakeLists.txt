# framework/: the generic typed dataflow-graph core (namespace cmpflow). Knows no domain.
file(GLOB framework_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cmpflow_framework SHARED ${framework_sources})
target_include_directories(cmpflow_framework PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpflow_framework PRIVATE ${CMPFLOW_YAML_TARGET} ${CMAKE_DL_LIBS}
                      PUBLIC Threads::Threads)
target_compile_definitions(cmpflow_framework PRIVATE CMPFLOW_VERSION="${PROJECT_VERSION}")
cmpflow_warnings(cmpflow_framework)
