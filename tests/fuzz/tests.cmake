# The scene reader under fuzzing (scene_fuzz.cpp). Under ctest, the same target
# with a file driver runs the seed corpus (examples/scenes) and every input that
# once failed (regressions/); scripts/fuzz.sh builds the libFuzzer form with clang
# (SPHFEM_BUILD_FUZZERS=ON) and fuzzes for the minutes given.
find_package(nlohmann_json 3 REQUIRED)
add_executable(test_scene_fuzz_corpus "${CMAKE_CURRENT_LIST_DIR}/scene_fuzz.cpp")
target_compile_definitions(test_scene_fuzz_corpus PRIVATE SPHFEM_FUZZ_DRIVER)
target_link_libraries(test_scene_fuzz_corpus PRIVATE sphfem_dev nlohmann_json::nlohmann_json)
add_test(NAME fuzz.scene.corpus
         COMMAND test_scene_fuzz_corpus "${PROJECT_SOURCE_DIR}/examples/scenes" "${CMAKE_CURRENT_LIST_DIR}/regressions")
set_tests_properties(fuzz.scene.corpus PROPERTIES LABELS fuzz TIMEOUT 120)

option(SPHFEM_BUILD_FUZZERS "Build the libFuzzer targets (clang only)" OFF)
if(SPHFEM_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SPHFEM_BUILD_FUZZERS needs clang (libFuzzer); got ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_executable(scene_fuzz "${CMAKE_CURRENT_LIST_DIR}/scene_fuzz.cpp")
  target_link_libraries(scene_fuzz PRIVATE sphfem_dev nlohmann_json::nlohmann_json)
  target_compile_options(scene_fuzz PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
  target_link_options(scene_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
