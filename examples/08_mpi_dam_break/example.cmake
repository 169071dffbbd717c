# The dam break on MPI ranks, where MPI is found (sphfem::mpi). Its source is
# main.mpi.cpp, outside the glob of the single-process examples. The quick run goes
# on two ranks, one thread each (about 2 s).
if(TARGET sphfem::mpi)
  add_executable(08_mpi_dam_break "${CMAKE_CURRENT_LIST_DIR}/main.mpi.cpp")
  target_link_libraries(08_mpi_dam_break PRIVATE sphfem_dev sphfem::mpi CLI11::CLI11)
  if(SPHFEM_BUILD_TESTS)
    foreach(_dim 2 3)
      add_test(NAME example.08_mpi_dam_break.${_dim}d.quick
               COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 ${SPHFEM_MPIEXEC_OVERSUBSCRIBE} ${MPIEXEC_PREFLAGS}
                       $<TARGET_FILE:08_mpi_dam_break> ${MPIEXEC_POSTFLAGS} --quick --dim ${_dim} --threads 1
                       --out "${CMAKE_CURRENT_BINARY_DIR}/quick/08_mpi_dam_break_${_dim}d")
      set_tests_properties(example.08_mpi_dam_break.${_dim}d.quick PROPERTIES LABELS "example;mpi" TIMEOUT 300
                           PROCESSORS 2
                           ENVIRONMENT_MODIFICATION "OMPI_ALLOW_RUN_AS_ROOT=set:1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=set:1")
    endforeach()
  endif()
endif()
# Frames on two ranks read back with VTK's parallel reader (python3-vtk9): one piece
# per rank, every particle once per frame.
if(TARGET sphfem::mpi AND SPHFEM_BUILD_TESTS)
  set(_sphfem_pvtu_out "${CMAKE_CURRENT_BINARY_DIR}/quick/08_mpi_dam_break_frames")
  add_test(NAME example.08_mpi_dam_break.pvtu_readback
           COMMAND bash -c "rm -rf \"$4\" && \"$1\" $2 2 $3 \"$5\" --quick --threads 1 --frames-per-second 100 --out \"$4\" && /usr/bin/python3 \"$6\" \"$4\" 2"
                   pvtu_readback ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} "${SPHFEM_MPIEXEC_OVERSUBSCRIBE}"
                   "${_sphfem_pvtu_out}" $<TARGET_FILE:08_mpi_dam_break> "${PROJECT_SOURCE_DIR}/tests/mpi/read_pvtu.py")
  set_tests_properties(example.08_mpi_dam_break.pvtu_readback PROPERTIES LABELS "example;mpi" TIMEOUT 300 PROCESSORS 2
                       ENVIRONMENT_MODIFICATION "OMPI_ALLOW_RUN_AS_ROOT=set:1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=set:1")
endif()
