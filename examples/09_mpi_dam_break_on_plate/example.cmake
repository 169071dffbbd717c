# The paper's coupled scene on MPI ranks, where MPI is found (sphfem::mpi). Its source
# is main.mpi.cpp, outside the glob of the single-process examples. The quick runs
# (dx = 10 mm to 0.32 s, one thread per rank): one rank with the two single-process
# runs of --reference (about 18 s), two and four ranks (6 and 12 s on 2 cores); then
# tests/mpi/compare_coupled.py compares their CSVs.
if(TARGET sphfem::mpi)
  add_executable(09_mpi_dam_break_on_plate "${CMAKE_CURRENT_LIST_DIR}/main.mpi.cpp")
  target_link_libraries(09_mpi_dam_break_on_plate PRIVATE sphfem_dev sphfem::mpi CLI11::CLI11)
  if(SPHFEM_BUILD_TESTS)
    set(_sphfem_09_out "${CMAKE_CURRENT_BINARY_DIR}/quick/09_mpi_dam_break_on_plate")
    set(_sphfem_09_env "OMPI_ALLOW_RUN_AS_ROOT=set:1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=set:1;OMP_NUM_THREADS=set:1")
    foreach(_run IN ITEMS "np1;1;--reference" "np2;2;" "np4;4;")
      list(GET _run 0 _name)
      list(GET _run 1 _np)
      list(SUBLIST _run 2 -1 _extra)
      add_test(NAME example.09_mpi_dam_break_on_plate.${_name}
               COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${_np} ${SPHFEM_MPIEXEC_OVERSUBSCRIBE} ${MPIEXEC_PREFLAGS}
                       $<TARGET_FILE:09_mpi_dam_break_on_plate> ${MPIEXEC_POSTFLAGS} --quick --threads 1 ${_extra}
                       --out "${_sphfem_09_out}/${_name}")
      set_tests_properties(example.09_mpi_dam_break_on_plate.${_name} PROPERTIES LABELS "example;mpi" TIMEOUT 300
                           PROCESSORS ${_np} FIXTURES_SETUP sphfem_09_runs ENVIRONMENT_MODIFICATION "${_sphfem_09_env}")
    endforeach()
    add_test(NAME example.09_mpi_dam_break_on_plate.compare
             COMMAND /usr/bin/python3 "${PROJECT_SOURCE_DIR}/tests/mpi/compare_coupled.py" "${_sphfem_09_out}/np1"
                     "${_sphfem_09_out}/np2" "${_sphfem_09_out}/np4")
    set_tests_properties(example.09_mpi_dam_break_on_plate.compare PROPERTIES LABELS "example;mpi" TIMEOUT 60
                         FIXTURES_REQUIRED sphfem_09_runs)
  endif()
endif()
