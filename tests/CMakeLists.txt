find_package(doctest REQUIRED)

# doctest's main() is compiled once and linked into every test program.
add_library(sphfem_test_main STATIC test_main.cpp)
target_link_libraries(sphfem_test_main PUBLIC sphfem_dev doctest::doctest)

math(EXPR _sphfem_test_timeout "300 * ${SPHFEM_TEST_TIMEOUT_SCALE}")

# One executable per tests/<module>/<name>.test.cpp, registered as <module>.<name>.
# Globbing keeps parallel work on different modules free of merge conflicts.
file(GLOB_RECURSE _sphfem_tests CONFIGURE_DEPENDS
     RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*.test.cpp")
foreach(_src IN LISTS _sphfem_tests)
  get_filename_component(_module "${_src}" DIRECTORY)
  get_filename_component(_name "${_src}" NAME_WE)
  set(_target "test_${_module}_${_name}")
  add_executable(${_target} "${_src}")
  target_link_libraries(${_target} PRIVATE sphfem_test_main)
  add_test(NAME "${_module}.${_name}" COMMAND ${_target})
  set_tests_properties("${_module}.${_name}" PROPERTIES LABELS "${_module}" TIMEOUT ${_sphfem_test_timeout})
endforeach()

# Extra registrations (scripts, consumer builds) live beside their module.
file(GLOB _sphfem_test_cmake CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*/tests.cmake")
foreach(_f IN LISTS _sphfem_test_cmake)
  include("${_f}")
endforeach()

# Busy-waiting OpenMP threads burn whole time slices when ctest -j runs two
# multi-threaded programs on two cores; sleeping waiters change no result.
get_property(_sphfem_dir_tests DIRECTORY PROPERTY TESTS)
if(_sphfem_dir_tests)
  set_tests_properties(${_sphfem_dir_tests} PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
endif()
