# One fuzzer's short CTest run: its seeds copied into a scratch corpus, the harness adds the seeds
# it derives ($CMPFLOW_FUZZ_SEED_OUT), then libFuzzer runs for SECONDS. Any crash, sanitizer report
# or timeout fails the test and leaves the input in SCRATCH/ (crash-*, timeout-*, oom-*).
#   cmake -DFUZZER=prog -DSCRATCH=dir -DSECONDS=12 -DSEEDS="dir;dir" -P run_fuzzer.cmake
file(REMOVE_RECURSE ${SCRATCH})
file(MAKE_DIRECTORY ${SCRATCH}/corpus)
foreach(dir ${SEEDS})
  file(GLOB_RECURSE seeds LIST_DIRECTORIES false ${dir}/*)
  foreach(s ${seeds})
    file(RELATIVE_PATH rel ${dir} ${s})
    string(REPLACE "/" "_" flat ${rel})
    configure_file(${s} ${SCRATCH}/corpus/${flat} COPYONLY)
  endforeach()
endforeach()
execute_process(
  COMMAND ${CMAKE_COMMAND} -E env CMPFLOW_FUZZ_SEED_OUT=${SCRATCH}/corpus
          ${FUZZER} ${SCRATCH}/corpus -max_total_time=${SECONDS} -timeout=25 -rss_limit_mb=2560
          -max_len=65536 -artifact_prefix=${SCRATCH}/ -print_final_stats=1
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${FUZZER} found a failing input (exit ${rc}); it is in ${SCRATCH}/")
endif()
