# tests/sph/dam_break_front.test.cpp checks the front that the --quick run writes.
if(SPHFEM_BUILD_TESTS)
  set_tests_properties(example.02_dam_break.quick PROPERTIES FIXTURES_SETUP example_02_front)
  # The three additions together at Martin & Moyce's column: laminar viscosity,
  # no-slip floor and a gate lifted at 0.75 m/s, to T = 2.6 (about 12 s). The run
  # must complete: a blow-up stops it with the step, time and particle (exit 1).
  add_test(NAME example.02_dam_break.laminar_no_slip_gate.quick
           COMMAND 02_dam_break --quick --width 0.05715 --laminar 1e-6 --no-slip-floor --gate-speed 0.75
                   --frames-per-second 0 --out "${CMAKE_CURRENT_BINARY_DIR}/quick/02_dam_break_laminar_no_slip_gate")
  set_tests_properties(example.02_dam_break.laminar_no_slip_gate.quick PROPERTIES LABELS example TIMEOUT 300)
  # The column in 3-D (4 dx deep, free-slip side walls) and in 2-D at dx = A/25:
  # both fronts against Martin & Moyce, the two deviations within 2 points (about 10 s).
  add_test(NAME example.02_dam_break.3d.quick
           COMMAND 02_dam_break --quick --dim 3 --width 0.05715 --frames-per-second 0
                   --out "${CMAKE_CURRENT_BINARY_DIR}/quick/02_dam_break_3d")
  set_tests_properties(example.02_dam_break.3d.quick PROPERTIES LABELS example TIMEOUT 300)
endif()
