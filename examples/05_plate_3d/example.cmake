# The 2-D/3-D consistency check: the paper's scene extruded in depth (4 dx, the plate
# spanning it with u_y = 0) against the same scene in 2-D at the same dx and dt; the
# program exits 1 unless the peak tip displacement and its time agree within 3 %.
if(SPHFEM_BUILD_TESTS)
  add_test(NAME example.05_plate_3d.extruded.quick
           COMMAND 05_plate_3d --quick --extruded --out "${CMAKE_CURRENT_BINARY_DIR}/quick/05_plate_3d_extruded")
  set_tests_properties(example.05_plate_3d.extruded.quick PROPERTIES LABELS example TIMEOUT 600)
endif()
