# plugins/primitives: RBF basis, ProMP fit / reconstruct / condition, DMP fit and integration.
# cmpflow_primitives_lib is the pure numerics (Eigen, the header-only value types weights.hpp and
# trajectory.hpp, and the Policy interface; no framework), so that tests and benchmarks link it
# alone; the plugin wraps it in nodes.
add_library(cmpflow_primitives_lib STATIC
  src/basis.cpp
  src/derivative.cpp
  src/position.cpp
  src/dmp.cpp
  src/promp.cpp
  src/policies.cpp)
set_target_properties(cmpflow_primitives_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(cmpflow_primitives_lib PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_SOURCE_DIR}/../common/types/include)
target_link_libraries(cmpflow_primitives_lib PUBLIC cmpflow_policy Eigen3::Eigen)
cmpflow_warnings(cmpflow_primitives_lib)


cmpflow_add_plugin(primitives
  SOURCES src/plugin.cpp src/fit_nodes.cpp src/rollout_nodes.cpp src/promp_nodes.cpp
          src/demo_nodes.cpp
  LIBS cmpflow_primitives_lib cmpflow_types)
