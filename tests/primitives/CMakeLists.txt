# Unit tests of the primitives numerics (the pure library only: no framework needed).
cmpflow_add_test(primitives_basis_test SOURCES basis_test.cpp LIBS cmpflow_primitives_lib)
cmpflow_add_test(primitives_position_test SOURCES position_test.cpp LIBS cmpflow_primitives_lib)
cmpflow_add_test(primitives_dmp_test SOURCES dmp_test.cpp LIBS cmpflow_primitives_lib)
cmpflow_add_test(primitives_promp_test SOURCES promp_test.cpp LIBS cmpflow_primitives_lib)
cmpflow_add_test(primitives_policy_test SOURCES policy_test.cpp LIBS cmpflow_primitives_lib)
