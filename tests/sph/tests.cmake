# The dam-break front check reads what example 02 --quick writes (its ctest run is
# the fixture that produces it), so it needs the examples.
target_compile_definitions(test_sph PRIVATE
  SPHFEM_DAM_BREAK_FRONT_CSV="${PROJECT_BINARY_DIR}/examples/quick/02_dam_break/front.csv")
if(SPHFEM_BUILD_EXAMPLES)
  set_tests_properties(sph.dam_break_front PROPERTIES FIXTURES_REQUIRED example_02_front)
else()
  set_tests_properties(sph.dam_break_front PROPERTIES DISABLED TRUE)
endif()
