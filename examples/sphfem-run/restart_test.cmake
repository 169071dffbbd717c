# ctest script: checkpoint and restart of sphfem-run are exact and refuse what they must.
#   cmake -DPROG=... -DSCENE=quick_plate.json -DCASE=... -DWORK=dir -P restart_test.cmake
# The scene is quick_plate.json --quick to t = 0.25 s (the surge reaches the plate at
# 0.16 s, so the checkpoints hold a plate in contact). "Identical" below means: every
# CSV byte for byte, and summary.json line for line except the fields of the machine
# and the wall clock (wall time, speed, flushes, memory, output size and their estimates, checkpoints).
# exact_1thread, exact_2threads: a run without checkpoint options (the reference); a
#   run with --checkpoint-at 0.2 (1 thread) or --checkpoint-every 0.5 (2 threads) is
#   identical to it (a checkpoint does not change the run); the run resumed from the
#   checkpoint it left is identical to it.
# sigterm:     a run sent SIGTERM exits 143 leaving a checkpoint; resumed, it is
#              identical to the reference.
# fluid_only:  the scene without its plate (no tip or energy series), to 0.1 s with
#              --checkpoint-at 0.05: the resumed run is identical to the reference.
# refused:     a checkpoint with a byte flipped, with another format version, one of
#              another scene (--end-time), a folder without one, and bad option values:
#              exit 1 with a message naming the file and the rule, nothing written.
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
# Sleeping OpenMP waiters: ctest -j runs two multi-threaded programs on two cores,
# where spinning ones burn whole time slices (they change no result).
set(ENV{OMP_WAIT_POLICY} PASSIVE)
set(common --quick --no-plots)
# END and AT may be given (-DEND=, -DAT=): the end time and the --checkpoint-at time.
if(NOT DEFINED END)
  set(END 0.25)
endif()
if(NOT DEFINED AT)
  set(AT 0.2)
endif()

function(run_prog name rc_expect)
  execute_process(COMMAND "${PROG}" ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL ${rc_expect})
    message(FATAL_ERROR "restart_test ${CASE}: ${name}: exit code ${rc}, expected ${rc_expect}\nstdout: ${out}\nstderr: ${err}")
  endif()
  set(err "${err}" PARENT_SCOPE)
  set(out "${out}" PARENT_SCOPE)
endfunction()

set(test_name "restart_test ${CASE}")
set(machine_fields "wall_time_s|particle_steps_per_second|csv_flushes|csv_flush_wall_s|peak_resident_bytes|estimated_memory_bytes|estimated_output_bytes|output_bytes|checkpoints_written|resumed_at_s")
include("${CMAKE_CURRENT_LIST_DIR}/same_run.cmake")

if(CASE MATCHES "^exact_([12])thread")
  set(threads ${CMAKE_MATCH_1})
  set(args "${SCENE}" ${common} --end-time ${END} --threads ${threads})
  run_prog(reference 0 ${args} --out "${WORK}/ref")
  if(threads EQUAL 1)
    run_prog(checkpointing 0 ${args} --checkpoint-at ${AT} --out "${WORK}/ck")
  else()
    run_prog(checkpointing 0 ${args} --checkpoint-every 0.5 --out "${WORK}/ck")
  endif()
  if(NOT out MATCHES "checkpoint at step [0-9]+, t = ")
    message(FATAL_ERROR "restart_test ${CASE}: the checkpointing run did not report a checkpoint:\n${out}")
  endif()
  same_as_reference("${WORK}/ref" "${WORK}/ck" "the run writing checkpoints")
  run_prog(resumed 0 ${args} --resume "${WORK}/ck" --out "${WORK}/res")
  if(NOT out MATCHES "resumed from [^\n]*checkpoint.bin at step [0-9]+, t = ([0-9.e-]+) s")
    message(FATAL_ERROR "restart_test ${CASE}: the resumed run did not say where it resumed:\n${out}")
  endif()
  message(STATUS "restart_test ${CASE}: resumed at t = ${CMAKE_MATCH_1} s")
  same_as_reference("${WORK}/ref" "${WORK}/res" "the resumed run")
elseif(CASE STREQUAL "sigterm")
  set(args "${SCENE}" ${common} --end-time ${END} --threads 1)
  run_prog(reference 0 ${args} --out "${WORK}/ref")
  execute_process(COMMAND sh -c "\"$0\" \"$@\" & p=$!; sleep 2; kill -TERM $p; wait $p" "${PROG}" ${args}
                          --out "${WORK}/stopped"
                  TIMEOUT 60 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 143)
    message(FATAL_ERROR "restart_test sigterm: exit code ${rc}, expected 143 (did the run end within 2 s?)\nstdout: ${out}\nstderr: ${err}")
  endif()
  if(NOT EXISTS "${WORK}/stopped/checkpoint.bin")
    message(FATAL_ERROR "restart_test sigterm: no checkpoint.bin after SIGTERM\nstdout: ${out}")
  endif()
  run_prog(resumed 0 ${args} --resume "${WORK}/stopped")
  same_as_reference("${WORK}/ref" "${WORK}/stopped" "the run stopped by SIGTERM and resumed in its folder")
elseif(CASE STREQUAL "fluid_only")
  file(READ "${SCENE}" text)
  string(JSON text SET "${text}" plates "[]")
  string(JSON text SET "${text}" probes plate_tip "false")
  string(JSON text SET "${text}" name "\"quick_fluid\"")
  file(WRITE "${WORK}/fluid_only.json" "${text}")
  set(args "${WORK}/fluid_only.json" ${common} --end-time 0.1 --threads 2)
  run_prog(reference 0 ${args} --out "${WORK}/ref")
  run_prog(checkpointing 0 ${args} --checkpoint-at 0.05 --out "${WORK}/ck")
  same_as_reference("${WORK}/ref" "${WORK}/ck" "the fluid-only run writing a checkpoint")
  run_prog(resumed 0 ${args} --resume "${WORK}/ck" --out "${WORK}/res")
  same_as_reference("${WORK}/ref" "${WORK}/res" "the resumed fluid-only run")
elseif(CASE STREQUAL "refused")
  set(args "${SCENE}" ${common} --end-time 0.02 --threads 1)
  run_prog(checkpointing 0 ${args} --checkpoint-at 0.01 --out "${WORK}/ck")
  # expect(name, regex, args...): exit 1, stderr matching regex, no --out folder made.
  function(expect name regex)
    run_prog(${name} 1 ${ARGN} --out "${WORK}/out_${name}")
    if(NOT err MATCHES "${regex}")
      message(FATAL_ERROR "restart_test refused: ${name}: stderr does not match \"${regex}\":\n${err}")
    endif()
    if(EXISTS "${WORK}/out_${name}")
      message(FATAL_ERROR "restart_test refused: ${name}: the refused run wrote ${WORK}/out_${name}")
    endif()
    message(STATUS "restart_test refused: ${name}: ${err}")
  endfunction()
  # A copy of the checkpoint with byte `offset` xor-ed with `mask`, or set to `value`.
  function(patched name offset op byte)
    file(MAKE_DIRECTORY "${WORK}/${name}")
    execute_process(COMMAND /usr/bin/python3 -c
                            "import sys; b = bytearray(open(sys.argv[1], 'rb').read()); k = int(sys.argv[3]); v = int(sys.argv[5]); b[k] = b[k] ^ v if sys.argv[4] == 'xor' else v; open(sys.argv[2], 'wb').write(b)"
                            "${WORK}/ck/checkpoint.bin" "${WORK}/${name}/checkpoint.bin" ${offset} ${op} ${byte}
                    RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "restart_test refused: could not patch the checkpoint")
    endif()
  endfunction()
  patched(flipped 1000 xor 1)
  expect(corrupted "sphfem-run: checkpoint [^\n]*/flipped/checkpoint\\.bin: its checksum does not match its contents"
         ${args} --resume "${WORK}/flipped")
  patched(version 8 set 99)
  expect(format_version "sphfem-run: checkpoint [^\n]*/version/checkpoint\\.bin: format version 99, but this program reads version [0-9]+"
         ${args} --resume "${WORK}/version")
  expect(other_scene "sphfem-run: checkpoint [^\n]*/ck/checkpoint\\.bin: written for another scene"
         "${SCENE}" ${common} --end-time 0.03 --threads 1 --resume "${WORK}/ck")
  file(MAKE_DIRECTORY "${WORK}/empty")
  expect(missing "sphfem-run: checkpoint [^\n]*/empty/checkpoint\\.bin: cannot be opened" ${args} --resume "${WORK}/empty")
  expect(no_folder "--resume: Directory does not exist" ${args} --resume "${WORK}/nowhere")
  expect(every_zero "--checkpoint-every: must be a time in s, finite and > 0 \\(got \"0\"\\)" ${args} --checkpoint-every 0)
  expect(at_negative "--checkpoint-at: must be a time in s, finite and > 0 \\(got \"-1\"\\)" ${args} --checkpoint-at 0.01,-1)
  expect(at_text "--checkpoint-at: must be a time in s, finite and > 0 \\(got \"soon\"\\)" ${args} --checkpoint-at soon)
  expect(at_past_end "sphfem-run: --checkpoint-at 0.5 must lie before the end time 0.02 s" ${args} --checkpoint-at 0.5)
else()
  message(FATAL_ERROR "restart_test: unknown CASE ${CASE}")
endif()
