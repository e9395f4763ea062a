# Fails when schemas/graph.schema.json differs from what `cmpflow schema` prints now.
execute_process(COMMAND ${CMPFLOW} schema --out ${OUT} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmpflow schema failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${SCHEMA} ${OUT} RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  message(FATAL_ERROR "schemas/graph.schema.json is stale: regenerate it with\n"
                      "  build/bin/cmpflow schema --out schemas/graph.schema.json\n"
                      "(fresh copy: ${OUT})")
endif()
