if(CMPFLOW_CORE_ONLY)  # the domain plugins are not part of a core-only tree
  return()
endif()
cmpflow_add_test(eval_tests SOURCES eval_test.cpp LIBS cmpflow_framework cmpflow_types cmpflow_report
                 ${OpenCV_LIBS})
add_dependencies(eval_tests cmpflow_eval cmpflow_common_types)
cmpflow_add_test(eval_paired_tests SOURCES paired_test.cpp LIBS cmpflow_framework cmpflow_types
                 cmpflow_report)
add_dependencies(eval_paired_tests cmpflow_eval cmpflow_common_types)
