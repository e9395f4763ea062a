# plugins/baxter: the simulated Baxter (namespace cmpflow::baxter). cmpflow_baxter_lib holds the
# robot model (own URDF via urdfdom), kinematics, IK, reachability and the Bullet world; the plugin
# .so only wraps nodes around it.
file(GLOB baxter_lib_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cmpflow_baxter_lib STATIC ${baxter_lib_sources})
set_target_properties(cmpflow_baxter_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(cmpflow_baxter_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# cmpflow_framework for cmpflow::Error, cmpflow_types for the table and the verdict,
# cmpflow_policy for Policy; Bullet stays private (World hides it behind a pimpl).
target_link_libraries(cmpflow_baxter_lib PUBLIC cmpflow_framework cmpflow_types cmpflow_policy
                      cmpflow_draw Eigen3::Eigen
                      ${OpenCV_LIBS} opencv_videoio
                      PRIVATE PkgConfig::BULLET PkgConfig::URDFDOM)
# The URDF is data: share/cmpflow/urdf (installed from urdf/; the build tree links it).
cmpflow_add_data(urdf DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/urdf)
cmpflow_warnings(cmpflow_baxter_lib)

cmpflow_add_plugin(baxter SOURCES plugin/nodes.cpp plugin/video_node.cpp LIBS cmpflow_baxter_lib cmpflow_types)
