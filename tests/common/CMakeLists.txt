# Tests of plugins/common: one per library, each linking that library alone (types_test,
# dataset_test, table_test, policy_test), and the common_types plugin that registers them all.
cmpflow_add_test(common_types_test SOURCES types_test.cpp LIBS cmpflow_types)
# HDF5 too: a test corrupts a written file in place.
cmpflow_add_test(common_dataset_test SOURCES dataset_test.cpp LIBS cmpflow_dataset cmpflow_hdf5)
cmpflow_add_test(common_table_test SOURCES table_test.cpp LIBS cmpflow_report)
cmpflow_add_test(common_policy_test SOURCES policy_test.cpp LIBS cmpflow_policy)
cmpflow_add_test(common_plugin_test SOURCES plugin_test.cpp LIBS cmpflow_framework)
target_compile_definitions(common_plugin_test PRIVATE
                           CMPFLOW_PLUGIN_DIR="${CMPFLOW_PLUGIN_OUTPUT_DIR}")
add_dependencies(common_plugin_test cmpflow_common_types)
cmpflow_add_test(common_draw_test SOURCES text_test.cpp LIBS cmpflow_draw opencv_imgproc)
