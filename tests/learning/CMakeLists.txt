# Tests of plugins/learning. networks_test includes torch (slow to compile); the others use the
# torch-free API in learning.hpp.
if(TARGET cmpflow_learning_lib)
  cmpflow_add_test(learning_networks_test SOURCES networks_test.cpp LIBS cmpflow_learning_lib
                   LABELS learning)
  cmpflow_add_test(learning_training_test SOURCES training_test.cpp LIBS cmpflow_learning_lib
                   LABELS learning)
  cmpflow_add_test(learning_data_parallel_test SOURCES data_parallel_test.cpp
                   LIBS cmpflow_learning_lib LABELS learning)
  cmpflow_add_test(learning_perception_test SOURCES perception_test.cpp LIBS cmpflow_learning_lib
                   LABELS learning)
  cmpflow_add_test(learning_environment_test SOURCES environment_test.cpp
                   LIBS cmpflow_learning_lib LABELS learning)
  cmpflow_add_test(learning_yaw_test SOURCES yaw_test.cpp LIBS cmpflow_learning_lib
                   LABELS learning)
  # The C++ numbers tests/python/test_models.py compares cmpflow.models with (not a test itself).
  add_executable(model_reference model_reference.cpp)
  target_link_libraries(model_reference PRIVATE cmpflow_learning_lib)
  cmpflow_warnings(model_reference)
endif()
if(TARGET cmpflow_learning)
  cmpflow_add_test(learning_graph_test SOURCES graph_test.cpp
                   LIBS cmpflow_dataset cmpflow_report cmpflow_policy ${OpenCV_LIBS} LABELS learning)
  add_dependencies(learning_graph_test cmpflow_learning cmpflow_common_types)
  if(TARGET cmpflow_sampling)
    add_dependencies(learning_graph_test cmpflow_sampling)
  endif()
  cmpflow_add_test(learning_yaw_nodes_test SOURCES yaw_nodes_test.cpp
                   LIBS cmpflow_dataset cmpflow_report ${OpenCV_LIBS} LABELS learning)
  add_dependencies(learning_yaw_nodes_test cmpflow_learning cmpflow_common_types)
endif()
# apps/weight_variance: bad usage and a missing file are clear errors (its numbers are quoted in
# docs/learning.md from a real dataset).
add_test(NAME weight_variance_usage COMMAND weight_variance)
set_tests_properties(weight_variance_usage PROPERTIES PASS_REGULAR_EXPRESSION "usage: weight_variance")
add_test(NAME weight_variance_missing_file COMMAND weight_variance ${CMAKE_BINARY_DIR}/no-such.h5)
set_tests_properties(weight_variance_missing_file PROPERTIES
                     PASS_REGULAR_EXPRESSION "no-such.h5 does not exist")
