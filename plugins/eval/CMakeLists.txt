# plugins/eval: tables, figures and reports (namespace cmpflow::eval).
cmpflow_add_plugin(eval SOURCES src/tables.cpp src/figures.cpp src/plot.cpp src/curves.cpp
                   src/report.cpp src/paired.cpp src/plugin.cpp
                   LIBS cmpflow_types cmpflow_report cmpflow_draw ${OpenCV_LIBS})
target_include_directories(cmpflow_eval PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
