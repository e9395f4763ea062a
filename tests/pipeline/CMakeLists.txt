# The tiny end-to-end pipeline (graphs/tiny-e2e.yaml): every plugin in one graph, in-process.
# Added only when all the plugins it needs are part of the build; then a missing plugin fails.
set(cmpflow_pipeline_plugins cmpflow_scene cmpflow_primitives cmpflow_learning cmpflow_baxter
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
endif()
