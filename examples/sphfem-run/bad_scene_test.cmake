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
  # A linear EOS is readable but no compiled configuration has it: the message
  # names the nearest (paper, differing in the EOS) and the line to add.
  string(REPLACE "{\"type\": \"tait\", \"rho0\": 1000.0, \"gamma\": 7.0, \"c0\": \"auto\"}"
                 "{\"type\": \"linear\", \"rho0\": 1000.0, \"c0\": \"auto\"}" bad "${text}")
  set(expect "which is not one of the compiled configurations"
             "  paper (cubic spline, Tait, leap-frog, no diffusion, Monaghan viscosity, Q4-EAS, Wilson-theta, Rayleigh damping; has eos tait instead of linear_eos)"
             "Configuration<\"linear_eos\", sph::Linear>,")
elseif(CASE STREQUAL "deep_nesting")
  # 200 000 nested arrays (printing such a value used to overflow the stack).
  string(REPEAT "[" 200000 open)
  string(REPEAT "]" 200000 close)
  string(REPLACE "\"gravity\": [0.0, -9.81]" "\"gravity\": ${open}${close}" bad "${text}")
  set(expect "sphfem::scene: /gravity/0/0/0" "must nest arrays and objects at most 32 deep")
elseif(CASE STREQUAL "duplicate_key")
  # "dx" twice: the last one used to win silently.
  string(REPLACE "\"dx\": 0.005," "\"dx\": 0.005, \"dx\": 0.004," bad "${text}")
  set(expect "sphfem::scene: /dx must be given once (got a second \"dx\" in the same object)")
elseif(CASE STREQUAL "number_overflow")
  string(REPLACE "\"end_time\": 0.3" "\"end_time\": 1e400" bad "${text}")
  set(expect "sphfem::scene: /numerics/end_time must be a number in the range of a double")
elseif(CASE STREQUAL "huge_mesh")
  # A 100 000 x 100 000 plate: refused by the memory estimate, not by std::bad_alloc.
  string(REPLACE "\"divisions\": [4, 30]" "\"divisions\": [100000, 100000]" bad "${text}")
  set(expect "sphfem-run: the scene needs about" "(--max-memory); the largest part is the plates' dense modal analysis"
             "lower /plates/k/divisions")
elseif(CASE STREQUAL "tiny_dx")
  # dx = 1e-6 m: 8e10 particles.
  string(REPLACE "\"dx\": 0.005," "\"dx\": 1e-6," bad "${text}")
  set(expect "sphfem-run: the scene needs about" "the largest part is the fluid" "8e+10 particles; raise /dx")
elseif(CASE STREQUAL "absurd_output")
  # A frame every 10 microseconds for 0.3 s and one at the end: 30 002 frames of 3 200 particles.
  string(REPLACE "\"frames_per_second\": 20.0" "\"frames_per_second\": 100000.0" bad "${text}")
  set(args --max-output 1GB)
  set(expect "sphfem-run: the run would write about" "30002 VTU frames" "(--max-output); lower /output/frames_per_second")
# 3-D cases (SCENE = plate_3d.json).
elseif(CASE STREQUAL "solids_3d")
  # Rigid solids are 2-D polygons.
  string(REPLACE "\"gravity\": [0.0, 0.0, -9.81]," "\"solids\": [{\"x0\": 0.5, \"y0\": 0, \"width\": 0.1, \"height\": 0.1}], \"gravity\": [0.0, 0.0, -9.81],"
         bad "${text}")
  set(expect "sphfem::scene: /solids must not be given in a 3-D scene")
elseif(CASE STREQUAL "plate_past_depth_3d")
  # The plate's front at y = 0.15 m puts its back at 0.25 m, past the tank's 0.2 m depth.
  string(REPLACE "\"x0\": 0.395, \"y0\": 0.05," "\"x0\": 0.395, \"y0\": 0.15," bad "${text}")
  set(expect "sphfem::scene: /plates/0 must lie inside the tank x [0, 0.8], y [0, 0.2], z [0, 0.6] (got x [0.395, 0.405], y [0.15, 0.25], z [0, 0.1])")
elseif(CASE STREQUAL "point_2d_in_3d")
  string(REPLACE "[[0.8, 0.1, 0.02]," "[[0.8, 0.02]," bad "${text}")
  set(expect "sphfem::scene: /probes/pressure/0 must be a point [x, y, z] of three numbers, m")
elseif(CASE STREQUAL "not_compiled_3d")
  # The full-integration hexahedron is the configuration q4's, compiled in 2-D only.
  string(REPLACE "\"element\": \"hex8_eas\"" "\"element\": \"hex8\"" bad "${text}")
  set(expect "sphfem-run: the scene is 3-D and asks for configuration q4" "which is compiled in 2-D only (3-D: paper, paper_undamped, neo_hookean)"
             "add \"q4\" to the list `compiled_3d`")
else()
  message(FATAL_ERROR "bad_scene_test: unknown CASE ${CASE}")
endif()
if(bad STREQUAL text)
  message(FATAL_ERROR "bad_scene_test: the edit for ${CASE} did not apply to ${SCENE}")
endif()
file(WRITE "${WORK}/bad.json" "${bad}")
execute_process(COMMAND "${PROG}" "${WORK}/bad.json" --out "${WORK}/out" --no-plots ${args}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "bad_scene_test ${CASE}: exit code ${rc}, expected 1\nstdout: ${out}\nstderr: ${err}")
endif()
foreach(e IN LISTS expect)
  string(FIND "${err}" "${e}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "bad_scene_test ${CASE}: stderr lacks \"${e}\":\n${err}")
  endif()
endforeach()
if(EXISTS "${WORK}/out")
  message(FATAL_ERROR "bad_scene_test ${CASE}: ${WORK}/out was created for a bad scene")
endif()
message(STATUS "bad_scene_test ${CASE}: exit 1, message: ${err}")
