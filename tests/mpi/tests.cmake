# The fluid and the coupled system on MPI ranks (include/sphfem/mpi), where MPI is
# found: each program runs under mpirun on 1, 2 and 4 ranks (oversubscribed where the
# launcher is Open MPI's), one OpenMP thread per rank. Their sources are `*.mpi.cpp`,
# outside the glob of the single-process test programs.
if(TARGET sphfem::mpi)
  foreach(_program distributed_fluid distributed_coupled)
    add_executable(test_mpi_${_program} "${CMAKE_CURRENT_LIST_DIR}/${_program}.mpi.cpp")
    target_link_libraries(test_mpi_${_program} PRIVATE sphfem_dev sphfem::mpi doctest::doctest)
    foreach(_np 1 2 4)
      add_test(NAME mpi.${_program}.np${_np}
               COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${_np} ${SPHFEM_MPIEXEC_OVERSUBSCRIBE} ${MPIEXEC_PREFLAGS}
                       $<TARGET_FILE:test_mpi_${_program}> ${MPIEXEC_POSTFLAGS})
      # ENVIRONMENT is set for the whole folder afterwards (tests/CMakeLists.txt); these add to it.
      set_tests_properties(mpi.${_program}.np${_np} PROPERTIES LABELS mpi TIMEOUT ${_sphfem_test_timeout}
                           PROCESSORS ${_np}
                           ENVIRONMENT_MODIFICATION
                           "OMP_NUM_THREADS=set:1;OMPI_ALLOW_RUN_AS_ROOT=set:1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=set:1")
    endforeach()
  endforeach()
endif()
