# ctest script: writes a broken copy of a scene into WORK, runs PROG on it and
# checks exit code 1, the error message, and that --out was not created.
#   cmake -DPROG=... -DSCENE=quick_plate.json -DCASE=<case> -DWORK=dir -P bad_scene_test.cmake
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
file(READ "${SCENE}" text)
if(CASE STREQUAL "negative_size")
  # The tank gets a negative width.
  string(REPLACE "\"tank\": {\"width\": 0.8" "\"tank\": {\"width\": -0.8" bad "${text}")
  set(expect "sphfem::scene: /tank/width must")
elseif(CASE STREQUAL "water_overlaps_plate")
  # The water column reaches past the plate at x = 0.395 .. 0.405.
  string(REPLACE "\"width\": 0.2, \"height\": 0.4}" "\"width\": 0.5, \"height\": 0.4}" bad "${text}")
  set(expect "sphfem::scene: /water/0 must not overlap the plate /plates/0")
elseif(CASE STREQUAL "unknown_configuration")
  # A linear EOS is readable but no pre-instantiated configuration has it.
  string(REPLACE "{\"type\": \"tait\", \"rho0\": 1000.0, \"gamma\": 7.0, \"c0\": \"auto\"}"
                 "{\"type\": \"linear\", \"rho0\": 1000.0, \"c0\": \"auto\"}" bad "${text}")
  set(expect "not one of the pre-instantiated configurations")
else()
  message(FATAL_ERROR "bad_scene_test: unknown CASE ${CASE}")
endif()
if(bad STREQUAL text)
  message(FATAL_ERROR "bad_scene_test: the edit for ${CASE} did not apply to ${SCENE}")
endif()
file(WRITE "${WORK}/bad.json" "${bad}")
execute_process(COMMAND "${PROG}" "${WORK}/bad.json" --out "${WORK}/out" --no-plots
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "bad_scene_test ${CASE}: exit code ${rc}, expected 1\nstdout: ${out}\nstderr: ${err}")
endif()
string(FIND "${err}" "${expect}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "bad_scene_test ${CASE}: stderr lacks \"${expect}\":\n${err}")
endif()
if(EXISTS "${WORK}/out")
  message(FATAL_ERROR "bad_scene_test ${CASE}: ${WORK}/out was created for a bad scene")
endif()
message(STATUS "bad_scene_test ${CASE}: exit 1, message: ${err}")
