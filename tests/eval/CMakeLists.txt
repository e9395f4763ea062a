cmpflow_add_test(eval_tests SOURCES eval_test.cpp LIBS cmpflow_framework cmpflow_types cmpflow_report
                 ${OpenCV_LIBS})
add_dependencies(eval_tests cmpflow_eval cmpflow_common_types)
