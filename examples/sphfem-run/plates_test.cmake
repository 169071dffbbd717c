# ctest script: the scenes of plates held by solids or made of several materials,
# --quick. CASE selects the scene's checks:
#   hanging  hanging_plate.json (dx = 10 mm, 0.3 s): the run finishes with the quick
#            checks (action = reaction, no particle deep in the plate), the flap's
#            free end is pushed downstream (peak tip ux > 1 mm), and the water that
#            ran out under it reaches the gauge at x = 0.6 m;
#   two      two_plates.json (dx = 10 mm, 0.4 s): the run finishes with the quick
#            checks, and each plate's damping is its own (two different Rayleigh pairs);
#   sloshing sloshing_baffle.json (dx = 10 mm, 1.5 s): the run finishes with the quick
#            checks and the energy monitor (whose budget counts the frame's work), the
#            water at the left wall rises and falls by more than 5 mm, and the
#            baffle's tip moves by more than 0.5 mm.
#   cmake -DPROG=... -DSCENE=... -DCASE=hanging|two|sloshing -DWORK=dir -P plates_test.cmake
set(TEST "plates_test ${CASE}")
include("${CMAKE_CURRENT_LIST_DIR}/run_quick.cmake")
file(READ "${WORK}/out/summary.json" summary)
string(JSON done GET "${summary}" completed)
if(NOT done)
  message(FATAL_ERROR "${TEST}: the run did not complete:\n${summary}")
endif()
# Reads KEY of summary.json into the caller's variable KEY; stops the script with
# WHAT and the value unless it is above MIN.
function(summary_above key min what)
  string(JSON v GET "${summary}" ${key})
  if(NOT v GREATER min)
    message(FATAL_ERROR "${TEST}: ${what} ${v} m (expected > ${min} m)")
  endif()
  set(${key} ${v} PARENT_SCOPE)
endfunction()
if(CASE STREQUAL "hanging")
  summary_above(peak_tip_ux_m 0.001 "the flap's tip moved downstream at its peak by")
  gauge_wet(2 0.005 wet)
  if(NOT wet)
    message(FATAL_ERROR "${TEST}: the gauge at x = 0.6 m beyond the flap never saw water")
  endif()
  string(JSON crossings GET "${summary}" solid_crossings)
  message(STATUS "${TEST}: finished; flap tip ux ${peak_tip_ux_m} m at its peak, ${crossings} particles put back out of the wall")
elseif(CASE STREQUAL "two")
  string(JSON n LENGTH "${summary}" plate_rayleigh_alpha0_per_s)
  if(NOT n EQUAL 2)
    message(FATAL_ERROR "${TEST}: ${n} Rayleigh pairs in summary.json (expected one per plate, 2)")
  endif()
  string(JSON a00 GET "${summary}" plate_rayleigh_alpha0_per_s 0)
  string(JSON a01 GET "${summary}" plate_rayleigh_alpha0_per_s 1)
  string(JSON a10 GET "${summary}" plate_rayleigh_alpha1_s 0)
  string(JSON a11 GET "${summary}" plate_rayleigh_alpha1_s 1)
  if(a00 EQUAL a01 OR a10 EQUAL a11)
    message(FATAL_ERROR "${TEST}: the plates share a Rayleigh coefficient (${a00}, ${a10}; ${a01}, ${a11})")
  endif()
  message(STATUS "${TEST}: finished; Rayleigh alpha0, alpha1: plate 0 ${a00} 1/s, ${a10} s; plate 1 ${a01} 1/s, ${a11} s")
elseif(CASE STREQUAL "sloshing")
  summary_above(peak_tip_displacement_m 0.0005 "the baffle's tip moved at most")
  # The gauge at x = 0.02 m (second column of gauges.csv): its range over the run,
  # in micrometres (cmake's math() has integers only).
  file(STRINGS "${WORK}/out/gauges.csv" rows)
  set(lo 1000000000)
  set(hi -1)
  foreach(row IN LISTS rows)
    string(REPLACE "," ";" cells "${row}")
    list(LENGTH cells n)
    if(n GREATER 1)
      list(GET cells 1 h)
      if(h MATCHES "^([0-9]+)\\.?([0-9]*)$")
        set(whole "${CMAKE_MATCH_1}")
        string(SUBSTRING "${CMAKE_MATCH_2}000000" 0 6 frac)
        string(REGEX REPLACE "^0+([0-9])" "\\1" frac "${frac}")
        math(EXPR um "${whole} * 1000000 + ${frac}")
        if(um LESS lo)
          set(lo ${um})
        endif()
        if(um GREATER hi)
          set(hi ${um})
        endif()
      endif()
    endif()
  endforeach()
  math(EXPR range "${hi} - ${lo}")
  if(hi LESS 0 OR range LESS 5000)
    message(FATAL_ERROR "${TEST}: the water at the left wall ranged ${lo} to ${hi} micrometres (expected a range above 5 mm)")
  endif()
  string(JSON excess GET "${summary}" max_energy_growth_fraction)
  message(STATUS "${TEST}: finished; water at the left wall between ${lo} and ${hi} micrometres, baffle tip ${peak_tip_displacement_m} m at most, "
                 "largest energy growth ${excess} of the scale")
else()
  message(FATAL_ERROR "plates_test: unknown CASE '${CASE}'")
endif()
