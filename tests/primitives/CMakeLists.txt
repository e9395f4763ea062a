# Unit tests of the primitives numerics (the pure library only: no framework needed).
if(CMPFLOW_CORE_ONLY)  # the domain plugins are not part of a core-only tree
  return()
endif()
cmpflow_add_test(primitives_basis_test SOURCES basis_test.cpp LIBS cmpflow_primitives_lib)
cmpflow_add_test(primitives_position_test SOURCES position_test.cpp LIBS cmpflow_primitives_lib)
cmpflow_add_test(primitives_dmp_test SOURCES dmp_test.cpp LIBS cmpflow_primitives_lib)
cmpflow_add_test(primitives_promp_test SOURCES promp_test.cpp LIBS cmpflow_primitives_lib)
cmpflow_add_test(primitives_policy_test SOURCES policy_test.cpp LIBS cmpflow_primitives_lib)

# Nodes and graphs: need the framework, the common types and the plugin built.
foreach(t nodes graph)
  cmpflow_add_test(primitives_${t}_test SOURCES ${t}_test.cpp
                   LIBS cmpflow_primitives_lib cmpflow_types cmpflow_framework)
  target_compile_definitions(primitives_${t}_test PRIVATE
                             CMPFLOW_PLUGIN_DIR="${CMPFLOW_PLUGIN_OUTPUT_DIR}")
  add_dependencies(primitives_${t}_test cmpflow_primitives cmpflow_common_types)
endforeach()

