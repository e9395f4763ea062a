# Runs over many processes on loopback (apps/c10d, docs/distributed.md): the Communicator's
# byte readers (in-process), and ranks started by `cmpflow launch` or by hand on ports free at run
# time (dist_cases.sh). Every case takes a few seconds; the heartbeat cases use a 3 s limit.
cmpflow_add_test(dist_bytes_test SOURCES bytes_test.cpp LIBS cmpflow_framework cmpflow_dist_settings
                 LABELS dist)
target_include_directories(dist_bytes_test PRIVATE ${CMAKE_SOURCE_DIR}/framework/src)  # byte_streams
cmpflow_add_test(dist_activity_test SOURCES activity_test.cpp LIBS cmpflow_framework LABELS dist)
if(NOT CMPFLOW_WITH_C10D)
  return()
endif()
add_executable(dist_peer dist_peer.cpp)
target_link_libraries(dist_peer PRIVATE cmpflow_c10d)
set_target_properties(dist_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
cmpflow_warnings(dist_peer)
set(cases collectives_2 collectives_3 run_local run_2 launch_usage rank_too_big world_zero
    rank_not_a_number rank_without_world unreachable duplicate_rank duplicate_rank0 graph_mismatch
    plugin_mismatch token_missing token_different killed_rank killed_rank0 rank_fails
    run_rank_killed run_rank0_fails oversized launch_sigterm shard_tiny_e2e place_2
    shard_rank_killed trace_2 file_ticks_2)
foreach(c ${cases})
  add_test(NAME dist_${c} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dist_cases.sh ${c})
  set_tests_properties(dist_${c} PROPERTIES TIMEOUT 60 LABELS dist ENVIRONMENT
    "CMPFLOW=$<TARGET_FILE:cmpflow>;PEER=$<TARGET_FILE:dist_peer>;SRC=${CMAKE_SOURCE_DIR};TEST_PLUGINS=${CMAKE_BINARY_DIR}/tests/plugins/good")
endforeach()
# Data-parallel training (learning.Train*'s data_parallel) on 1 and 2 ranks: dp_cases.sh.
if(TARGET cmpflow_learning_lib)
  foreach(c train_1_vs_2)
    add_test(NAME dist_dp_${c} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dp_cases.sh ${c})
    set_tests_properties(dist_dp_${c} PROPERTIES TIMEOUT 120 LABELS dist ENVIRONMENT
      "CMPFLOW=$<TARGET_FILE:cmpflow>;SRC=${CMAKE_SOURCE_DIR}")
  endforeach()
endif()
