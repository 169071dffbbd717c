# ctest script: sphfem-run's checkpoints on MPI ranks (one file per rank) are exact and
# refuse what they must.
#   cmake -DMPIEXEC=... -DNPFLAG=-np -DMPIFLAGS="--oversubscribe;..." -DPROG=... -DSCENE=quick_plate.json -DCASE=...
#         -DWORK=dir -P mpi_restart_test.cmake
# The scene is quick_plate.json --quick to t = 0.25 s on 2 ranks with --balance count
# (the slabs follow the particle counts, so a run is the same on every repetition).
# "Identical" means what restart_test.cmake means, with the exchange time and the load
# imbalance (wall clocks) among the machine's fields.
# exact:   a run writing a checkpoint at t = 0.2 s is identical to the run without;
#          resumed from it on 2 ranks, identical again.
# sigterm: mpirun sent SIGTERM stops every rank after the same step, exit 143, one
#          checkpoint file per rank; resumed in its folder, identical to the reference.
# refused: that checkpoint resumed on 1 rank, on 4 ranks, in one process, and on 2 ranks
#          with --cuts bisection: exit 1 with a message naming the rank count, the
#          missing file or the cuts, nothing written.
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
set(args "${SCENE}" --quick --no-plots --end-time 0.25 --balance count)

# run_ranks(name rc_expect np args...): mpirun -np np PROG args.
function(run_ranks name rc_expect np)
  execute_process(COMMAND ${MPIEXEC} ${NPFLAG} ${np} ${MPIFLAGS} "${PROG}" ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL ${rc_expect})
    message(FATAL_ERROR "mpi_restart_test ${CASE}: ${name}: exit code ${rc}, expected ${rc_expect}\nstdout: ${out}\nstderr: ${err}")
  endif()
  set(err "${err}" PARENT_SCOPE)
  set(out "${out}" PARENT_SCOPE)
endfunction()

set(test_name "mpi_restart_test ${CASE}")
set(machine_fields "wall_time_s|particle_steps_per_second|csv_flushes|csv_flush_wall_s|peak_resident_bytes|estimated_memory_bytes|estimated_output_bytes|output_bytes|checkpoints_written|resumed_at_s|exchange_wall_s_per_step|load_imbalance")
include("${CMAKE_CURRENT_LIST_DIR}/same_run.cmake")

if(CASE STREQUAL "exact")
  run_ranks(reference 0 2 ${args} --out "${WORK}/ref")
  run_ranks(checkpointing 0 2 ${args} --checkpoint-at 0.2 --out "${WORK}/ck")
  if(NOT out MATCHES "checkpoint at step [0-9]+, t = ")
    message(FATAL_ERROR "mpi_restart_test exact: the checkpointing run did not report a checkpoint:\n${out}")
  endif()
  foreach(r 000000 000001)
    if(NOT EXISTS "${WORK}/ck/checkpoint.r${r}.ckpt")
      message(FATAL_ERROR "mpi_restart_test exact: no ${WORK}/ck/checkpoint.r${r}.ckpt")
    endif()
  endforeach()
  same_as_reference("${WORK}/ref" "${WORK}/ck" "the run writing checkpoints")
  run_ranks(resumed 0 2 ${args} --resume "${WORK}/ck" --out "${WORK}/res")
  if(NOT out MATCHES "resumed from [^\n]*checkpoint.r000000.ckpt at step [0-9]+, t = ([0-9.e-]+) s")
    message(FATAL_ERROR "mpi_restart_test exact: the resumed run did not say where it resumed:\n${out}")
  endif()
  same_as_reference("${WORK}/ref" "${WORK}/res" "the resumed run")
elseif(CASE STREQUAL "sigterm")
  run_ranks(reference 0 2 ${args} --out "${WORK}/ref")
  execute_process(COMMAND sh -c "\"$0\" \"$@\" & p=$!; sleep 3; kill -TERM $p; wait $p" ${MPIEXEC} ${NPFLAG} 2 ${MPIFLAGS}
                          "${PROG}" ${args} --out "${WORK}/stopped"
                  TIMEOUT 60 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0)
    message(FATAL_ERROR "mpi_restart_test sigterm: the run ended within 3 s, before the signal\nstdout: ${out}")
  endif()
  if(NOT "${out}${err}" MATCHES "stopped by signal 15")
    message(FATAL_ERROR "mpi_restart_test sigterm: exit code ${rc}, and the run does not say it stopped by SIGTERM\nstdout: ${out}\nstderr: ${err}")
  endif()
  foreach(r 000000 000001)
    if(NOT EXISTS "${WORK}/stopped/checkpoint.r${r}.ckpt")
      message(FATAL_ERROR "mpi_restart_test sigterm: no checkpoint.r${r}.ckpt after SIGTERM\nstdout: ${out}")
    endif()
  endforeach()
  run_ranks(resumed 0 2 ${args} --resume "${WORK}/stopped")
  same_as_reference("${WORK}/ref" "${WORK}/stopped" "the run stopped by SIGTERM and resumed in its folder")
elseif(CASE STREQUAL "refused")
  set(short "${SCENE}" --quick --no-plots --end-time 0.02 --balance count)
  run_ranks(checkpointing 0 2 ${short} --checkpoint-at 0.01 --out "${WORK}/ck")
  function(expect name regex np)
    if(np EQUAL 0)
      execute_process(COMMAND "${PROG}" ${short} --resume "${WORK}/ck" --out "${WORK}/out_${name}"
                      RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    else()
      execute_process(COMMAND ${MPIEXEC} ${NPFLAG} ${np} ${MPIFLAGS} "${PROG}" ${short} ${ARGN} --resume "${WORK}/ck"
                              --out "${WORK}/out_${name}"
                      RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
    endif()
    if(NOT rc EQUAL 1 OR NOT err MATCHES "${regex}")
      message(FATAL_ERROR "mpi_restart_test refused: ${name}: exit code ${rc} (expected 1), stderr does not match \"${regex}\":\n${err}")
    endif()
    if(EXISTS "${WORK}/out_${name}")
      message(FATAL_ERROR "mpi_restart_test refused: ${name}: the refused run wrote ${WORK}/out_${name}")
    endif()
    message(STATUS "mpi_restart_test refused: ${name}: ${err}")
  endfunction()
  expect(one_rank "checkpoint [^\n]*/ck/checkpoint\\.r000000\\.ckpt holds rank 0 of 2 ranks: resume it under mpirun -np 2 \\(this run has 1\\)" 1)
  expect(four_ranks "checkpoint [^\n]*/ck/checkpoint\\.r000000\\.ckpt holds rank 0 of 2 ranks: resume it under mpirun -np 2 \\(this run has 4\\)" 4)
  expect(one_process "checkpoint [^\n]*/ck/checkpoint\\.bin: [^\n]*the folder holds checkpoints of MPI ranks" 0)
  expect(other_cuts "checkpoint [^\n]*/ck/checkpoint\\.r000000\\.ckpt was cut by slabs: resume it with --cuts slabs \\(this run has --cuts bisection\\)" 2
         --cuts bisection)
else()
  message(FATAL_ERROR "mpi_restart_test: unknown CASE ${CASE}")
endif()
