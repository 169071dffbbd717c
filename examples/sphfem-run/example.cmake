# sphfem-run reads JSON scenes (scene_json.hpp) with nlohmann-json, which the
# library itself never needs. The program target comes from examples/CMakeLists.txt
# (examples/sphfem-run/main.cpp). The compiled configurations are the lines of the
# list `Compiled` in configurations.hpp. All of them are instantiated in one
# generated translation unit (configuration.cpp.in): most of a configuration's
# compile time is code every configuration shares (g++ -O3 here: one configuration
# alone 88 s, all twelve in one unit 141 s, against about 130 s each in units of
# their own). Each gets a ctest below.
if(TARGET sphfem-run)
  find_package(nlohmann_json 3 REQUIRED)
  set(_list "${CMAKE_CURRENT_LIST_DIR}/configurations.hpp")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_list}")
  file(STRINGS "${_list}" _lines REGEX "^ *Configuration<\"[a-z0-9_]+\"")
  set(_configs "")
  foreach(_line IN LISTS _lines)
    string(REGEX MATCH "Configuration<\"([a-z0-9_]+)\"" _ "${_line}")
    list(APPEND _configs "${CMAKE_MATCH_1}")
  endforeach()
  list(LENGTH _configs _count)
  if(_count EQUAL 0)
    message(FATAL_ERROR "sphfem-run: no configuration line found in ${_list}")
  endif()
  # The configurations also compiled in 3-D: the names on the line `compiled_3d{...}`.
  file(STRINGS "${_list}" _line_3d REGEX "compiled_3d\\{")
  string(REGEX MATCH "compiled_3d\\{([^}]*)\\}" _ "${_line_3d}")
  string(REGEX MATCHALL "\"[a-z0-9_]+\"" _quoted_3d "${CMAKE_MATCH_1}")
  set(_configs_3d "")
  foreach(_q IN LISTS _quoted_3d)
    string(REPLACE "\"" "" _q "${_q}")
    list(APPEND _configs_3d "${_q}")
  endforeach()
  # One unit per run function: `run` (runner.hpp) and, where MPI is found,
  # `run_distributed` (runner_mpi.hpp), which the two cores compile side by side.
  set(_functions run)
  if(_configs_3d)
    list(APPEND _functions run_3d)
  endif()
  if(TARGET sphfem::mpi)
    list(APPEND _functions run_distributed)
    target_link_libraries(sphfem-run PRIVATE sphfem::mpi)
    target_compile_definitions(sphfem-run PRIVATE SPHFEM_RUN_MPI=1)
  endif()
  foreach(_function IN LISTS _functions)
    set(_instantiations "")
    set(_names ${_configs})
    if(_function STREQUAL "run_3d")
      set(_names ${_configs_3d})
    endif()
    foreach(_name IN LISTS _names)
      string(APPEND _instantiations "template RunResult ${_function}<ConfigurationNamed<\"${_name}\">>(const sc::Scene&, "
                                    "const RunOptions&);\n")
    endforeach()
    if(_function STREQUAL "run")
      set(_header runner.hpp)
      set(_unit_name configurations.cpp)
    elseif(_function STREQUAL "run_3d")
      set(_header runner.hpp)
      set(_unit_name configurations_3d.cpp)
    else()
      set(_header runner_mpi.hpp)
      set(_unit_name configurations_mpi.cpp)
    endif()
    # Not in a folder named sphfem-run: that is the program's own path.
    set(_unit "${CMAKE_CURRENT_BINARY_DIR}/sphfem-run-configurations/${_unit_name}")
    configure_file("${CMAKE_CURRENT_LIST_DIR}/configuration.cpp.in" "${_unit}" @ONLY)
    target_sources(sphfem-run PRIVATE "${_unit}")
  endforeach()
  # main.cpp checks that the list has as many configurations as CMake found lines
  # (a configuration written over two lines would be missed here).
  target_compile_definitions(sphfem-run PRIVATE SPHFEM_RUN_CONFIGURATION_LINES=${_count})
  target_include_directories(sphfem-run PRIVATE "${CMAKE_CURRENT_LIST_DIR}")
  target_link_libraries(sphfem-run PRIVATE nlohmann_json::nlohmann_json)
  if(SPHFEM_BUILD_TESTS)
    # The paper's 10 mm damped scene, quick (dx = 5 mm, 3 200 particles): --quick
    # enforces action = reaction every step and no particle deeper than 0.5 dx in
    # the plate (exit 1 otherwise). 0.2 s: the surge reaches the plate at 0.16 s,
    # so 2 000 coupled steps are checked while the run stays well under a minute.
    add_test(NAME example.sphfem-run.plate_10mm_damped.quick
             COMMAND sphfem-run "${PROJECT_SOURCE_DIR}/examples/scenes/plate_10mm_damped.json" --quick --end-time 0.2
                     --no-plots
                     --out "${CMAKE_CURRENT_BINARY_DIR}/quick/sphfem-run-plate_10mm_damped")
    set_tests_properties(example.sphfem-run.plate_10mm_damped.quick PROPERTIES LABELS example TIMEOUT 900)
    # Script tests: sphfem-run on quick_plate.json driven by a CMake script,
    # one test per case.
    function(_sphfem_run_script_test group script timeout)
      foreach(_case ${ARGN})
        add_test(NAME example.sphfem-run.${group}.${_case}
                 COMMAND ${CMAKE_COMMAND} -DPROG=$<TARGET_FILE:sphfem-run>
                         -DSCENE=${PROJECT_SOURCE_DIR}/examples/scenes/quick_plate.json -DCASE=${_case}
                         -DWORK=${CMAKE_CURRENT_BINARY_DIR}/${group}/${_case}
                         -P "${CMAKE_CURRENT_LIST_DIR}/${script}")
        set_tests_properties(example.sphfem-run.${group}.${_case} PROPERTIES LABELS example TIMEOUT ${timeout})
      endforeach()
    endfunction()
    # Bad scene files (hostile ones too: docs/reliability.md): exit 1, the message,
    # nothing written in --out.
    _sphfem_run_script_test(bad_scene bad_scene_test.cmake 60 negative_size water_overlaps_plate unknown_configuration
                            deep_nesting duplicate_key number_overflow huge_mesh tiny_dx absurd_output)
    # The CSVs on disk are complete while a run goes on: a finished short run has
    # one row per probe sample, a killed one (after 8 s) its CSVs complete up to the
    # last flush and no summary.json; one stopped by SIGTERM ends its step and
    # writes everything; one under a file-size limit names the file it could not
    # write and leaves no part of it (flush_test.cmake).
    _sphfem_run_script_test(flush flush_test.cmake 120 complete interrupted sigterm file_limit)
    # Checkpoint and restart: a run resumed from a checkpoint (--checkpoint-at,
    # --checkpoint-every, SIGTERM; coupled on 1 and 2 threads, and fluid-only) writes
    # CSVs and summary physics identical to the run without checkpoints; corrupted,
    # foreign and other-version checkpoints and bad option values are refused before
    # any work (restart_test.cmake).
    _sphfem_run_script_test(restart restart_test.cmake 180 exact_1thread exact_2threads sigterm fluid_only refused)
    # "structure_walls": true reaches the plate (the run says so and finishes);
    # with central difference the scene is refused.
    _sphfem_run_script_test(structure_walls structure_walls_test.cmake 120 wilson central_difference)
    # A rigid step before the plate (step_and_plate.json, --quick): the run finishes,
    # counts the particles put back out of the step, and the surge passes it.
    add_test(NAME example.sphfem-run.step_and_plate.quick
             COMMAND ${CMAKE_COMMAND} -DPROG=$<TARGET_FILE:sphfem-run>
                     -DSCENE=${PROJECT_SOURCE_DIR}/examples/scenes/step_and_plate.json
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/step_and_plate -P "${CMAKE_CURRENT_LIST_DIR}/solids_test.cmake")
    set_tests_properties(example.sphfem-run.step_and_plate.quick PROPERTIES LABELS example TIMEOUT 300)
    # A flap hanging from a rigid wall (hanging_plate.json), two plates of different
    # materials (two_plates.json) and a sloshing tank with an elastic baffle
    # (sloshing_baffle.json), --quick (plates_test.cmake).
    foreach(_case hanging_plate two_plates sloshing_baffle)
      string(REGEX REPLACE "_.*" "" _check "${_case}")
      add_test(NAME example.sphfem-run.${_case}.quick
               COMMAND ${CMAKE_COMMAND} -DPROG=$<TARGET_FILE:sphfem-run>
                       -DSCENE=${PROJECT_SOURCE_DIR}/examples/scenes/${_case}.json -DCASE=${_check}
                       -DWORK=${CMAKE_CURRENT_BINARY_DIR}/${_case} -P "${CMAKE_CURRENT_LIST_DIR}/plates_test.cmake")
      set_tests_properties(example.sphfem-run.${_case}.quick PROPERTIES LABELS example TIMEOUT 300)
    endforeach()
    # A piston wavemaker (wavemaker_kh1.json, --quick): the wave 2h from the paddle
    # against linear wavemaker theory within 5 % (wavemaker_test.cmake).
    add_test(NAME example.sphfem-run.wavemaker.quick
             COMMAND ${CMAKE_COMMAND} -DPROG=$<TARGET_FILE:sphfem-run>
                     -DSCENE=${PROJECT_SOURCE_DIR}/examples/scenes/wavemaker_kh1.json
                     -DCHECK=${PROJECT_SOURCE_DIR}/scripts/wavemaker_check.py
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/wavemaker -P "${CMAKE_CURRENT_LIST_DIR}/wavemaker_test.cmake")
    set_tests_properties(example.sphfem-run.wavemaker.quick PROPERTIES LABELS example TIMEOUT 600)
    # The fluid frames carry the particle id (read back with VTK, python3-vtk9).
    add_test(NAME example.sphfem-run.fluid_ids
             COMMAND ${CMAKE_COMMAND} -DPROG=$<TARGET_FILE:sphfem-run>
                     -DSCENE=${PROJECT_SOURCE_DIR}/examples/scenes/quick_plate.json
                     -DCHECK=${CMAKE_CURRENT_LIST_DIR}/fluid_ids_check.py
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/fluid_ids -P "${CMAKE_CURRENT_LIST_DIR}/fluid_ids_test.cmake")
    set_tests_properties(example.sphfem-run.fluid_ids PROPERTIES LABELS example TIMEOUT 120)
    # Every compiled configuration on a short coupled scene (quick_plate.json edited
    # to select it, dx = 10 mm, 0.32 s): crossings, action = reaction, the
    # structure's energy balance, no energy created, and the peak tip against the
    # dx = 2 mm run (configuration_check.py).
    # The list is the one above (configurations.hpp); the script reads what each
    # configuration fixes from `sphfem-run --list-configurations json`.
    foreach(_config IN LISTS _configs)
      add_test(NAME example.sphfem-run.configuration.${_config}
               COMMAND /usr/bin/python3 "${CMAKE_CURRENT_LIST_DIR}/configuration_check.py" $<TARGET_FILE:sphfem-run>
                       "${PROJECT_SOURCE_DIR}/examples/scenes/quick_plate.json" ${_config}
                       "${CMAKE_CURRENT_BINARY_DIR}/configuration/${_config}")
      set_tests_properties(example.sphfem-run.configuration.${_config} PROPERTIES LABELS example TIMEOUT 300)
    endforeach()
    # 3-D scenes (docs/3d.md): the 2-D plate scene extruded in depth against its 2-D
    # section at the same dx and dt (check_3d.py extruded); the narrow plate of
    # plate_3d.json with its quick checks and its frames read back with VTK (frames);
    # a checkpoint at 0.18 s (the plate in contact since 0.164 s) and the resume of the
    # extruded scene to 0.2 s, exact; bad 3-D scenes.
    foreach(_case extruded frames)
      if(_case STREQUAL "extruded")
        set(_scene plate_10mm_extruded_3d.json)
      else()
        set(_scene plate_3d.json)
      endif()
      add_test(NAME example.sphfem-run.three_d.${_case}
               COMMAND /usr/bin/python3 "${CMAKE_CURRENT_LIST_DIR}/check_3d.py" $<TARGET_FILE:sphfem-run>
                       "${PROJECT_SOURCE_DIR}/examples/scenes/${_scene}" "${CMAKE_CURRENT_BINARY_DIR}/three_d/${_case}" ${_case})
      set_tests_properties(example.sphfem-run.three_d.${_case} PROPERTIES LABELS example TIMEOUT 600 PROCESSORS 2)
    endforeach()
    add_test(NAME example.sphfem-run.three_d.restart
             COMMAND ${CMAKE_COMMAND} -DPROG=$<TARGET_FILE:sphfem-run>
                     -DSCENE=${PROJECT_SOURCE_DIR}/examples/scenes/plate_10mm_extruded_3d.json -DCASE=exact_1thread
                     -DEND=0.2 -DAT=0.18 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/three_d/restart
                     -P "${CMAKE_CURRENT_LIST_DIR}/restart_test.cmake")
    set_tests_properties(example.sphfem-run.three_d.restart PROPERTIES LABELS example TIMEOUT 600)
    foreach(_case solids_3d plate_past_depth_3d point_2d_in_3d not_compiled_3d)
      add_test(NAME example.sphfem-run.bad_scene.${_case}
               COMMAND ${CMAKE_COMMAND} -DPROG=$<TARGET_FILE:sphfem-run>
                       -DSCENE=${PROJECT_SOURCE_DIR}/examples/scenes/plate_3d.json -DCASE=${_case}
                       -DWORK=${CMAKE_CURRENT_BINARY_DIR}/bad_scene/${_case} -P "${CMAKE_CURRENT_LIST_DIR}/bad_scene_test.cmake")
      set_tests_properties(example.sphfem-run.bad_scene.${_case} PROPERTIES LABELS example TIMEOUT 60)
    endforeach()
    # Lobovsky et al. 2014 dam break, quick (dx = 10 mm): wall pressure against the
    # experiment, tolerances in lobovsky_test.cmake (docs/validation.md).
    add_test(NAME example.sphfem-run.lobovsky_2014_h300.quick
             COMMAND ${CMAKE_COMMAND} -DPROG=$<TARGET_FILE:sphfem-run>
                     -DSCENE=${PROJECT_SOURCE_DIR}/examples/scenes/lobovsky_2014_h300.json
                     -DCOMPARE=${PROJECT_SOURCE_DIR}/scripts/lobovsky_compare.py
                     -DDATA=${SPHFEM_DATA_DIR}/lobovsky_2014_h300_pressure.csv
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/lobovsky_quick -P "${CMAKE_CURRENT_LIST_DIR}/lobovsky_test.cmake")
    set_tests_properties(example.sphfem-run.lobovsky_2014_h300.quick PROPERTIES LABELS example TIMEOUT 600)
    if(TARGET sphfem::mpi)
      # sphfem-run under mpirun (one thread per rank): a coupled scene (quick_plate,
      # dx = 10 mm, through the first contact to 0.25 s), a fluid-only one (the
      # Lobovsky dam break to 0.6 s, past the wall impact), a rigid step before a plate
      # (step_and_plate, past the step to 0.25 s) and a moving tank with a baffle in
      # contact from the start (sloshing_baffle to 0.3 s, with --balance count: its
      # tip's u_y deviates by up to 0.9 of the bound, so the cuts must not follow the
      # timings), each in one process, in one process from a start moved by 1e-13 dx,
      # and on 1, 2 and 4 ranks in slabs and on 2 and 4 ranks cut by bisection; then
      # mpi_check.py compares each cut's runs with the single ones (its bounds are in
      # its header).
      set(_mpi_env "OMPI_ALLOW_RUN_AS_ROOT=set:1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=set:1;OMP_NUM_THREADS=set:1")
      foreach(_scene IN ITEMS "quick_plate;0.25" "lobovsky_2014_h300;0.6" "step_and_plate;0.25"
                              "sloshing_baffle;0.3;--balance;count")
        list(GET _scene 0 _name)
        list(GET _scene 1 _end)
        set(_extra "")
        list(LENGTH _scene _fields)
        if(_fields GREATER 2)
          list(SUBLIST _scene 2 -1 _extra)
        endif()
        set(_dir "${CMAKE_CURRENT_BINARY_DIR}/mpi/${_name}")
        set(_args "${PROJECT_SOURCE_DIR}/examples/scenes/${_name}.json" --quick --end-time ${_end} --no-plots ${_extra})
        add_test(NAME example.sphfem-run.mpi.${_name}.single COMMAND sphfem-run ${_args} --threads 1 --out "${_dir}/single")
        add_test(NAME example.sphfem-run.mpi.${_name}.perturbed
                 COMMAND sphfem-run ${_args} --threads 1 --perturb 1e-13 --out "${_dir}/perturbed")
        set(_runs example.sphfem-run.mpi.${_name}.single example.sphfem-run.mpi.${_name}.perturbed)
        foreach(_np 1 2 4)
          add_test(NAME example.sphfem-run.mpi.${_name}.np${_np}
                   COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${_np} ${SPHFEM_MPIEXEC_OVERSUBSCRIBE}
                           ${MPIEXEC_PREFLAGS} $<TARGET_FILE:sphfem-run> ${MPIEXEC_POSTFLAGS} ${_args} --out "${_dir}/np${_np}")
          set_tests_properties(example.sphfem-run.mpi.${_name}.np${_np} PROPERTIES PROCESSORS ${_np})
          list(APPEND _runs example.sphfem-run.mpi.${_name}.np${_np})
        endforeach()
        foreach(_np 2 4)
          add_test(NAME example.sphfem-run.mpi.${_name}.bisection.np${_np}
                   COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${_np} ${SPHFEM_MPIEXEC_OVERSUBSCRIBE}
                           ${MPIEXEC_PREFLAGS} $<TARGET_FILE:sphfem-run> ${MPIEXEC_POSTFLAGS} ${_args} --cuts bisection
                           --out "${_dir}/bisection_np${_np}")
          set_tests_properties(example.sphfem-run.mpi.${_name}.bisection.np${_np} PROPERTIES PROCESSORS ${_np})
          list(APPEND _runs example.sphfem-run.mpi.${_name}.bisection.np${_np})
        endforeach()
        set_tests_properties(${_runs} PROPERTIES LABELS "example;mpi" TIMEOUT 300 FIXTURES_SETUP sphfem_run_mpi_${_name}
                             ENVIRONMENT_MODIFICATION "${_mpi_env}")
        add_test(NAME example.sphfem-run.mpi.${_name}.compare
                 COMMAND /usr/bin/python3 "${CMAKE_CURRENT_LIST_DIR}/mpi_check.py" "${_dir}/single" "${_dir}/perturbed"
                         "${_dir}/np1" "${_dir}/np2" "${_dir}/np4")
        add_test(NAME example.sphfem-run.mpi.${_name}.compare_bisection
                 COMMAND /usr/bin/python3 "${CMAKE_CURRENT_LIST_DIR}/mpi_check.py" "${_dir}/single" "${_dir}/perturbed"
                         "${_dir}/np1" "${_dir}/bisection_np2" "${_dir}/bisection_np4")
        set_tests_properties(example.sphfem-run.mpi.${_name}.compare example.sphfem-run.mpi.${_name}.compare_bisection
                             PROPERTIES LABELS "example;mpi" TIMEOUT 120 FIXTURES_REQUIRED sphfem_run_mpi_${_name})
      endforeach()
      # A 3-D scene runs in one process only: refused under mpirun, before any work.
      add_test(NAME example.sphfem-run.mpi.three_d_refused
               COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 ${SPHFEM_MPIEXEC_OVERSUBSCRIBE} ${MPIEXEC_PREFLAGS}
                       $<TARGET_FILE:sphfem-run> ${MPIEXEC_POSTFLAGS} "${PROJECT_SOURCE_DIR}/examples/scenes/plate_3d.json"
                       --quick --no-plots --out "${CMAKE_CURRENT_BINARY_DIR}/mpi/three_d_refused")
      set_tests_properties(example.sphfem-run.mpi.three_d_refused PROPERTIES LABELS "example;mpi" TIMEOUT 60 PROCESSORS 2
                           ENVIRONMENT_MODIFICATION "${_mpi_env}"
                           PASS_REGULAR_EXPRESSION "is a 3-D scene, which runs in one process only")
      # Checkpoints on ranks: exact, after SIGTERM, and refused on another rank count
      # or in one process (mpi_restart_test.cmake).
      foreach(_case exact sigterm refused)
        add_test(NAME example.sphfem-run.mpi.restart.${_case}
                 COMMAND ${CMAKE_COMMAND} -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DNPFLAG=${MPIEXEC_NUMPROC_FLAG}
                         "-DMPIFLAGS=${SPHFEM_MPIEXEC_OVERSUBSCRIBE};${MPIEXEC_PREFLAGS}"
                         -DPROG=$<TARGET_FILE:sphfem-run> -DSCENE=${PROJECT_SOURCE_DIR}/examples/scenes/quick_plate.json
                         -DCASE=${_case} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/mpi/restart/${_case}
                         -P "${CMAKE_CURRENT_LIST_DIR}/mpi_restart_test.cmake")
        set_tests_properties(example.sphfem-run.mpi.restart.${_case} PROPERTIES LABELS "example;mpi" TIMEOUT 180
                             PROCESSORS 2 ENVIRONMENT_MODIFICATION "${_mpi_env}")
      endforeach()
    endif()
  endif()
endif()
