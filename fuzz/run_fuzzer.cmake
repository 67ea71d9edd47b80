# Runs one libFuzzer binary for a bounded time (called by the fuzz_* CTests):
#   cmake -DFUZZER=... -DWORK=dir -DSEEDS=dir[|dir...] -DARTIFACTS=prefix -DSECONDS=n [-DEXTRA=...] -P
# SEEDS folders are read only (new inputs go to WORK); missing ones are left out, so a seed
# folder in ../shared/data may be absent.
foreach(v FUZZER WORK SEEDS ARTIFACTS SECONDS)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_fuzzer.cmake: ${v} not set")
  endif()
endforeach()
file(MAKE_DIRECTORY "${WORK}")
get_filename_component(_artifact_dir "${ARTIFACTS}" DIRECTORY)
file(MAKE_DIRECTORY "${_artifact_dir}")
string(REPLACE "|" ";" _seed_list "${SEEDS}")
set(_seeds)
foreach(d IN LISTS _seed_list)
  if(IS_DIRECTORY "${d}")
    list(APPEND _seeds "${d}")
  endif()
endforeach()
set(_extra)
if(EXTRA)
  set(_extra "${EXTRA}")
endif()
execute_process(
  COMMAND "${FUZZER}" -max_total_time=${SECONDS} -timeout=10 -rss_limit_mb=2048
          -max_len=65536 -print_final_stats=1 -artifact_prefix=${ARTIFACTS} ${_extra}
          "${WORK}" ${_seeds}
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${FUZZER} failed (exit ${rc}); reproducer in ${_artifact_dir}")
endif()
