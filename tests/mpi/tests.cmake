# The fluid on MPI ranks (include/sphfem/mpi), where MPI is found: one program run
# under mpirun on 1, 2 and 4 ranks (oversubscribed where the launcher is Open MPI's),
# one OpenMP thread per rank. Its source is `*.mpi.cpp`, outside the glob of the
# single-process test programs.
if(TARGET sphfem::mpi)
  add_executable(test_mpi_distributed_fluid "${CMAKE_CURRENT_LIST_DIR}/distributed_fluid.mpi.cpp")
  target_link_libraries(test_mpi_distributed_fluid PRIVATE sphfem_dev sphfem::mpi doctest::doctest)
  set(_sphfem_mpi_over "")
  if(MPI_CXX_LIBRARY_VERSION_STRING MATCHES "Open MPI")
    set(_sphfem_mpi_over "--oversubscribe")
  endif()
  foreach(_np 1 2 4)
    add_test(NAME mpi.distributed_fluid.np${_np}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${_np} ${_sphfem_mpi_over} ${MPIEXEC_PREFLAGS}
                     $<TARGET_FILE:test_mpi_distributed_fluid> ${MPIEXEC_POSTFLAGS})
    # ENVIRONMENT is set for the whole folder afterwards (tests/CMakeLists.txt); these add to it.
    set_tests_properties(mpi.distributed_fluid.np${_np} PROPERTIES LABELS mpi TIMEOUT ${_sphfem_test_timeout}
                         PROCESSORS ${_np}
                         ENVIRONMENT_MODIFICATION
                         "OMP_NUM_THREADS=set:1;OMPI_ALLOW_RUN_AS_ROOT=set:1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=set:1")
  endforeach()
endif()
