# ctest script: what sphfem-run does not distribute is refused under mpirun -np 2
# before any work, with one message (rank 0's) that names it, exit status 1, and
# nothing written in --out.
#   cmake -DMPIEXEC=... -DMPIFLAGS="-np;2;..." -DPROG=... -DSOURCE=<repo> -DCASE=checkpoint
#         -DWORK=dir -P mpi_refused_test.cmake
set(scenes "${SOURCE}/examples/scenes")
if(CASE STREQUAL "checkpoint")
  set(args "${scenes}/quick_plate.json" --quick --checkpoint-at 0.05)
  set(expect "--checkpoint-every, --checkpoint-at and --resume are not available on MPI ranks")
else()
  message(FATAL_ERROR "mpi_refused_test: unknown CASE ${CASE}")
endif()
file(REMOVE_RECURSE "${WORK}")
execute_process(COMMAND ${MPIEXEC} ${MPIFLAGS} "${PROG}" ${args} --no-plots --out "${WORK}/out"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "mpi_refused_test ${CASE}: the run was not refused:\n${out}\n${err}")
endif()
if(NOT err MATCHES "${expect}")
  message(FATAL_ERROR "mpi_refused_test ${CASE}: the message does not say \"${expect}\":\n${err}")
endif()
string(REGEX MATCHALL "${expect}" said "${err}")
list(LENGTH said times)
if(NOT times EQUAL 1)
  message(FATAL_ERROR "mpi_refused_test ${CASE}: the message came ${times} times (rank 0 alone prints it):\n${err}")
endif()
if(EXISTS "${WORK}/out")
  message(FATAL_ERROR "mpi_refused_test ${CASE}: ${WORK}/out was created")
endif()
message(STATUS "mpi_refused_test ${CASE}: refused (status ${rc}): ${err}")
