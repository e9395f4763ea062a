# Tests of plugins/learning. networks_test includes torch (slow to compile); the others use the
# torch-free API in learning.hpp.
if(TARGET cmpflow_learning_lib)
  cmpflow_add_test(learning_networks_test SOURCES networks_test.cpp LIBS cmpflow_learning_lib
                   LABELS learning)
  cmpflow_add_test(learning_training_test SOURCES training_test.cpp LIBS cmpflow_learning_lib
                   LABELS learning)
endif()
if(TARGET cmpflow_learning)
  cmpflow_add_test(learning_graph_test SOURCES graph_test.cpp table_access.cpp LIBS cmpflow_common LABELS learning)
  add_dependencies(learning_graph_test cmpflow_learning cmpflow_common_types)
endif()
