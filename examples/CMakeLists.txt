# Each examples/NN_name/main.cpp is one program named NN_name; its --quick form is a
# regression test under ctest (examples double as tests). Every program reads its
# command line with CLI11 (Debian: libcli11-dev), which the library itself never
# needs; examples/common/ holds what the programs share (common/cli.hpp).
find_package(CLI11 CONFIG REQUIRED)
file(GLOB _sphfem_examples CONFIGURE_DEPENDS
     RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*/main.cpp")
foreach(_src IN LISTS _sphfem_examples)
  get_filename_component(_dir "${_src}" DIRECTORY)
  add_executable(${_dir} "${_src}")
  target_link_libraries(${_dir} PRIVATE sphfem_dev CLI11::CLI11)
  if(SPHFEM_BUILD_TESTS)
    add_test(NAME "example.${_dir}.quick"
             COMMAND ${_dir} --quick --out "${CMAKE_CURRENT_BINARY_DIR}/quick/${_dir}")
    set_tests_properties("example.${_dir}.quick" PROPERTIES LABELS example TIMEOUT 600)
  endif()
endforeach()
# Programs that need more than the library and CLI11 (JSON scenes, test fixtures)
# register themselves here.
file(GLOB _sphfem_example_cmake CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*/example.cmake")
foreach(_f IN LISTS _sphfem_example_cmake)
  include("${_f}")
endforeach()

# Busy-waiting OpenMP threads burn whole time slices when ctest -j runs two
# multi-threaded programs on two cores; sleeping waiters change no result.
get_property(_sphfem_dir_tests DIRECTORY PROPERTY TESTS)
if(_sphfem_dir_tests)
  set_tests_properties(${_sphfem_dir_tests} PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
  # Each run keeps its own limit, scaled like the unit tests' (SPHFEM_TEST_TIMEOUT_SCALE).
  if(NOT SPHFEM_TEST_TIMEOUT_SCALE EQUAL 1)
    foreach(_t IN LISTS _sphfem_dir_tests)
      get_test_property(${_t} TIMEOUT _limit)
      if(_limit)
        math(EXPR _limit "${_limit} * ${SPHFEM_TEST_TIMEOUT_SCALE}")
        set_tests_properties(${_t} PROPERTIES TIMEOUT ${_limit})
      endif()
    endforeach()
  endif()
endif()
