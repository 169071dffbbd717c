find_package(benchmark REQUIRED)
# One program per bench/<name>.bench.cpp; scripts/run_benchmarks.sh runs them all.
file(GLOB _sphfem_benches CONFIGURE_DEPENDS
     RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*.bench.cpp")
foreach(_src IN LISTS _sphfem_benches)
  get_filename_component(_name "${_src}" NAME_WE)
  add_executable(bench_${_name} "${_src}")
  target_link_libraries(bench_${_name} PRIVATE sphfem_dev benchmark::benchmark)
  if(SPHFEM_BENCH_NATIVE)
    target_compile_options(bench_${_name} PRIVATE -march=native)
  endif()
endforeach()
# Programs that are not Google Benchmarks but belong to the speed study.
add_executable(bench_memory_scaling memory_scaling.cpp)
target_link_libraries(bench_memory_scaling PRIVATE sphfem_dev)
