# plugins/common: the domain's shared value types, as a plain shared library every domain plugin
# links (lib/libcmpflow_common.so), plus a small plugin (lib/cmpflow/libcmpflow_common_types.so) that
# registers the types' names and serializers with the framework.
file(GLOB common_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cmpflow_common SHARED ${common_sources})
target_include_directories(cmpflow_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpflow_common PUBLIC cmpflow_framework Eigen3::Eigen ${OpenCV_LIBS} cmpflow_hdf5)
target_include_directories(cmpflow_common SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
cmpflow_warnings(cmpflow_common)

cmpflow_add_plugin(common_types SOURCES plugin/register.cpp LIBS cmpflow_common)
