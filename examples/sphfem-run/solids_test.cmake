# ctest script: step_and_plate.json (a rigid step before the plate), --quick
# (dx = 10 mm, 0.4 s: the surge climbs the step and reaches the plate at about 0.3 s).
# The run finishes with the quick checks (action = reaction, no particle deep in the
# plate), reports the particles put back out of the step (a number, not null), and
# the water gauge on the step's far side saw water, so the surge did pass the step.
#   cmake -DPROG=... -DSCENE=step_and_plate.json -DWORK=dir -P solids_test.cmake
set(TEST solids_test)
include("${CMAKE_CURRENT_LIST_DIR}/run_quick.cmake")
file(READ "${WORK}/out/summary.json" summary)
string(REGEX MATCH "\"solid_crossings\": ([0-9.e+-]+)" found "${summary}")
if(NOT found)
  message(FATAL_ERROR "solids_test: summary.json lacks a number for solid_crossings:\n${summary}")
endif()
set(crossings "${CMAKE_MATCH_1}")
string(REGEX MATCH "\"completed\": true" done "${summary}")
if(NOT done)
  message(FATAL_ERROR "solids_test: the run did not complete:\n${summary}")
endif()
# Water beyond the step: the gauge at x = 0.45 m (fourth column of gauges.csv)
# read a height above the floor at some time.
gauge_wet(3 0.005 wet)
if(NOT wet)
  message(FATAL_ERROR "solids_test: the gauge beyond the step never saw water")
endif()
message(STATUS "solids_test: finished; ${crossings} particles put back out of the step")
