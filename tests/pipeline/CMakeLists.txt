# The tiny end-to-end pipeline (graphs/tiny-e2e.yaml): every plugin in one graph, in-process.
# Added only when all the plugins it needs are part of the build; then a missing plugin fails.
set(cmpflow_pipeline_plugins cmpflow_scene cmpflow_primitives cmpflow_learning cmpflow_sampling cmpflow_baxter
    cmpflow_eval cmpflow_common_types)
set(cmpflow_pipeline_complete TRUE)
foreach(p ${cmpflow_pipeline_plugins})
  if(NOT TARGET ${p})
    set(cmpflow_pipeline_complete FALSE)
  endif()
endforeach()
if(cmpflow_pipeline_complete)
  cmpflow_add_test(pipeline_tiny_e2e_test SOURCES tiny_e2e_test.cpp LIBS cmpflow_report
                   LABELS pipeline TIMEOUT 240)
  add_dependencies(pipeline_tiny_e2e_test ${cmpflow_pipeline_plugins})
  # The graphs of the paper's experiments share their stages through the cache (keys compared).
  cmpflow_add_test(pipeline_shared_stages_test SOURCES shared_stages_test.cpp LIBS cmpflow_framework
                   LABELS pipeline)
  add_dependencies(pipeline_shared_stages_test ${cmpflow_pipeline_plugins})
  # SIGKILL at 20 points drawn from a printed seed (CMPFLOW_KILL_SEED repeats a draw), and a full
  # disk (a file-size limit) during a cache write and a dataset write: no partial entry, no
  # temporary, and the next run's outputs equal a clean run's bit for bit.
  add_test(NAME pipeline_kill_test
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_test.sh $<TARGET_FILE:cmpflow> ${CMAKE_SOURCE_DIR} 20)
  add_test(NAME pipeline_full_disk_test
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/full_disk_test.sh $<TARGET_FILE:cmpflow> ${CMAKE_SOURCE_DIR})
  # Same machine, graph, seed and thread counts: the same bytes, with 1 and with 2 threads.
  foreach(threads 1 2)
    add_test(NAME pipeline_bit_identity_test_${threads}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bit_identity_test.sh $<TARGET_FILE:cmpflow>
                     ${CMAKE_SOURCE_DIR} ${threads})
    set_tests_properties(pipeline_bit_identity_test_${threads} PROPERTIES TIMEOUT 240
                         LABELS pipeline)
  endforeach()
  set_tests_properties(pipeline_kill_test PROPERTIES TIMEOUT 480 LABELS "pipeline;slow")
  set_tests_properties(pipeline_full_disk_test PROPERTIES TIMEOUT 240 LABELS pipeline)
endif()
