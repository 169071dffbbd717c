# ctest script: the CSVs of sphfem-run are complete on disk while it runs.
#   cmake -DPROG=... -DSCENE=quick_plate.json -DCASE=complete|interrupted -DWORK=dir -P flush_test.cmake
# complete:    a run to --end-time 0.05 s: exit 0, summary.json, and tip.csv,
#              pressure.csv, energy.csv with one row per probe sample (1000 Hz:
#              t = 0, 0.001, ..., 0.05, i.e. 51 rows).
# interrupted: a run to 10 s killed after 8 s of wall time (--flush-every 0.5):
#              no summary.json, but the CSVs are there, every row has all its
#              columns, and the times run k / 1000 s without a gap.
# sigterm:     a run to 10 s sent SIGTERM after 4 s: exit 143 (128 + 15), the
#              message names the signal and the step; summary.json says
#              completed false, stopped_by_signal 15; the CSVs are complete, and
#              their last row is the step the run stopped at.
# file_limit:  a run without frames under `ulimit -f 16` (8 kB a file: sh counts
#              512-byte blocks), its CSVs rewritten every 0.2 s: the first CSV to
#              outgrow the limit stops the run before its end: exit 1, the
#              message and summary.json name that file; no temporary file is
#              left; every CSV holds complete rows (the failed one its previous
#              contents).
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
set(rate 1000)
if(CASE STREQUAL "complete")
  execute_process(COMMAND "${PROG}" "${SCENE}" --quick --end-time 0.05 --no-plots --out "${WORK}/out"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "flush_test complete: exit code ${rc}\nstdout: ${out}\nstderr: ${err}")
  endif()
  if(NOT EXISTS "${WORK}/out/summary.json")
    message(FATAL_ERROR "flush_test complete: no summary.json after a finished run")
  endif()
elseif(CASE STREQUAL "interrupted")
  execute_process(COMMAND "${PROG}" "${SCENE}" --quick --end-time 10 --flush-every 0.5 --no-plots --out "${WORK}/out"
                  TIMEOUT 8 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0)
    message(FATAL_ERROR "flush_test interrupted: the 10 s run finished within 8 s, nothing was interrupted")
  endif()
  if(EXISTS "${WORK}/out/summary.json")
    message(FATAL_ERROR "flush_test interrupted: summary.json exists after an interrupted run")
  endif()
elseif(CASE STREQUAL "sigterm")
  execute_process(COMMAND sh -c "\"$0\" \"$@\" & p=$!; sleep 4; kill -TERM $p; wait $p" "${PROG}" "${SCENE}" --quick
                          --end-time 10 --no-plots --out "${WORK}/out"
                  TIMEOUT 60 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 143)
    message(FATAL_ERROR "flush_test sigterm: exit code ${rc}, expected 143\nstdout: ${out}\nstderr: ${err}")
  endif()
  if(NOT err MATCHES "stopped by signal 15 \\(SIGTERM\\) after step [0-9]+ at t = ")
    message(FATAL_ERROR "flush_test sigterm: stderr does not name the signal and the step:\n${err}")
  endif()
  file(READ "${WORK}/out/summary.json" summary)
  string(JSON completed GET "${summary}" completed)
  string(JSON sig GET "${summary}" stopped_by_signal)
  string(JSON t_end GET "${summary}" simulated_time_s)
  if(completed OR NOT sig EQUAL 15)
    message(FATAL_ERROR "flush_test sigterm: summary.json has completed ${completed}, stopped_by_signal ${sig}")
  endif()
elseif(CASE STREQUAL "file_limit")
  # No frames: the CSVs are the files that grow; rewritten every 0.2 s of wall time.
  file(READ "${SCENE}" text)
  string(REPLACE "\"frames_per_second\": 20.0" "\"frames_per_second\": 0.0" text "${text}")
  file(WRITE "${WORK}/no_frames.json" "${text}")
  execute_process(COMMAND sh -c "ulimit -f 16; exec \"$0\" \"$@\"" "${PROG}" "${WORK}/no_frames.json" --quick
                          --end-time 0.1 --flush-every 0.2 --no-plots --out "${WORK}/out"
                  TIMEOUT 60 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 1)
    message(FATAL_ERROR "flush_test file_limit: exit code ${rc}, expected 1\nstdout: ${out}\nstderr: ${err}")
  endif()
  if(NOT err MATCHES "sphfem::io: cannot write [^\n]*/([a-z]+)\\.csv: write failed")
    message(FATAL_ERROR "flush_test file_limit: stderr does not name the CSV that failed:\n${err}")
  endif()
  set(failed "${CMAKE_MATCH_1}")
  file(GLOB_RECURSE left "${WORK}/out/*.tmp-*")
  if(left)
    message(FATAL_ERROR "flush_test file_limit: a temporary file was left: ${left}")
  endif()
  file(READ "${WORK}/out/summary.json" summary)
  string(JSON completed GET "${summary}" completed)
  string(JSON error GET "${summary}" error)
  string(JSON t_end GET "${summary}" simulated_time_s)
  if(completed OR NOT error MATCHES "${failed}\\.csv" OR NOT t_end LESS 0.1)
    message(FATAL_ERROR "flush_test file_limit: summary.json has completed ${completed}, stopped at t = ${t_end} s, "
                        "error \"${error}\"")
  endif()
  message(STATUS "flush_test file_limit: ${failed}.csv failed at t = ${t_end} s: ${err}")
else()
  message(FATAL_ERROR "flush_test: unknown CASE ${CASE}")
endif()

foreach(name tip pressure energy)
  set(f "${WORK}/out/${name}.csv")
  if(NOT EXISTS "${f}")
    message(FATAL_ERROR "flush_test ${CASE}: ${name}.csv missing (rc ${rc})\nstdout: ${out}\nstderr: ${err}")
  endif()
  file(STRINGS "${f}" lines)
  list(LENGTH lines n)
  math(EXPR rows "${n} - 1")
  list(GET lines 0 header)
  string(REGEX MATCHALL "," hc "${header}")
  list(LENGTH hc want)
  set(k 0)
  foreach(line IN LISTS lines)
    if(k GREATER 0)
      string(REGEX MATCHALL "," lc "${line}")
      list(LENGTH lc got)
      if(NOT got EQUAL want)
        message(FATAL_ERROR "flush_test ${CASE}: ${name}.csv row ${k} has ${got} commas, the header ${want}: ${line}")
      endif()
      string(REGEX MATCH "^[^,]+" t "${line}")
      math(EXPR j "${k} - 1")
      # |t - j / rate| < 1e-6 s, in integer microseconds (CMake has no floats).
      if(t MATCHES "e-")
        set(us 0)
      elseif(t MATCHES "^([0-9]+)(\\.([0-9]+))?$")
        set(ip "${CMAKE_MATCH_1}")
        set(fp "${CMAKE_MATCH_3}000000")
        string(SUBSTRING "${fp}" 0 6 fp)
        while(fp MATCHES "^0[0-9]")
          string(SUBSTRING "${fp}" 1 -1 fp)
        endwhile()
        math(EXPR us "${ip} * 1000000 + ${fp}")
      else()
        message(FATAL_ERROR "flush_test ${CASE}: ${name}.csv row ${k}: t = \"${t}\" is not a time")
      endif()
      math(EXPR expect_us "${j} * 1000000 / ${rate}")
      math(EXPR diff "${us} - ${expect_us}")
      # A run stopped by a signal samples the step it stopped at: its last row
      # lies between the sample before and the next one.
      math(EXPR period_us "1000000 / ${rate}")
      if(CASE STREQUAL "sigterm" AND k EQUAL rows AND diff LESS 0 AND diff GREATER -${period_us})
        set(diff 0)
      endif()
      if(diff GREATER 1 OR diff LESS -1)
        message(FATAL_ERROR "flush_test ${CASE}: ${name}.csv row ${k}: t = ${t}, expected ${j} / ${rate} s")
      endif()
    endif()
    math(EXPR k "${k} + 1")
  endforeach()
  if(CASE STREQUAL "complete" AND NOT rows EQUAL 51)
    message(FATAL_ERROR "flush_test complete: ${name}.csv has ${rows} rows, expected 51 (0 .. 0.05 s at ${rate} Hz)")
  endif()
  if(NOT CASE STREQUAL "complete" AND rows LESS 2)
    message(FATAL_ERROR "flush_test ${CASE}: ${name}.csv has ${rows} rows after seconds of wall time")
  endif()
  message(STATUS "flush_test ${CASE}: ${name}.csv: ${rows} complete rows")
endforeach()
