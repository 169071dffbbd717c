# Included by the ctest scripts of sphfem-run's example scenes: runs PROG on SCENE
# with --quick into WORK/out (emptied first, no plots) and stops the script with the
# program's output when it does not exit 0. TEST names the script in the message.
file(REMOVE_RECURSE "${WORK}")
execute_process(COMMAND "${PROG}" "${SCENE}" --quick --out "${WORK}/out" --no-plots
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${TEST}: exit code ${rc}\nstdout: ${out}\nstderr: ${err}")
endif()

# Sets OUT (in the caller) to TRUE when column COL of WORK/out/gauges.csv reads a
# water height above MIN (m) in some row, else FALSE.
function(gauge_wet col min out)
  if(NOT EXISTS "${WORK}/out/gauges.csv")
    message(FATAL_ERROR "${TEST}: no gauges.csv")
  endif()
  file(STRINGS "${WORK}/out/gauges.csv" rows)
  set(wet FALSE)
  foreach(row IN LISTS rows)
    string(REPLACE "," ";" cells "${row}")
    list(LENGTH cells n)
    if(n GREATER col)
      list(GET cells ${col} h)
      if(h MATCHES "^[0-9.]+(e[-+]?[0-9]+)?$" AND h GREATER min)
        set(wet TRUE)
      endif()
    endif()
  endforeach()
  set(${out} ${wet} PARENT_SCOPE)
endfunction()
