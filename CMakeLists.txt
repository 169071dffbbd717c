cmake_minimum_required(VERSION 3.23)
project(sphfem VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Header-only SPH-FEM fluid-structure interaction through contact mechanics")

# Options only matter when sphfem is the top-level project; a consumer that uses
# add_subdirectory gets the library target and nothing else by default.
set(_sphfem_top OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(_sphfem_top ON)
endif()
option(SPHFEM_BUILD_TESTS "Build the doctest suite" ${_sphfem_top})
option(SPHFEM_BUILD_EXAMPLES "Build the example programs" ${_sphfem_top})
option(SPHFEM_BUILD_BENCHMARKS "Build the Google Benchmark programs" OFF)
option(SPHFEM_BENCH_NATIVE "Compile the benchmark programs with -march=native (never the library's default)" OFF)
# Sanitized builds run several times slower; scripts/sanitize.sh scales the limits
# of the unit tests and of the examples' runs with it.
set(SPHFEM_TEST_TIMEOUT_SCALE 1 CACHE STRING "Factor on every test's time limit (unit tests: 300 s; examples: their own)")
set(SPHFEM_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the reference data (martin_moyce_1952_front.csv, ...)")

if(_sphfem_top AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# ---- the library: C++20 + Eigen, nothing else -------------------------------
add_library(sphfem INTERFACE)
add_library(sphfem::sphfem ALIAS sphfem)
target_compile_features(sphfem INTERFACE cxx_std_20)
target_link_libraries(sphfem INTERFACE Eigen3::Eigen)
file(GLOB_RECURSE _sphfem_headers CONFIGURE_DEPENDS
     RELATIVE "${PROJECT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/include/sphfem/*.hpp")
# The MPI headers belong to sphfem::mpi, below.
list(FILTER _sphfem_headers EXCLUDE REGEX "^include/sphfem/mpi/")
target_sources(sphfem INTERFACE
  FILE_SET HEADERS BASE_DIRS "${PROJECT_SOURCE_DIR}/include" FILES ${_sphfem_headers})

# ---- optional: the fluid on MPI ranks (sphfem::mpi, include/sphfem/mpi) ------
# Built, installed and tested only where MPI is found; nothing else depends on it.
# The C API only (no deprecated C++ bindings); the version string tells the tests
# whether the launcher is Open MPI's (which needs --oversubscribe beyond the cores).
set(MPI_CXX_SKIP_MPICXX TRUE)
set(MPI_DETERMINE_LIBRARY_VERSION TRUE)
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  add_library(sphfem_mpi INTERFACE)
  add_library(sphfem::mpi ALIAS sphfem_mpi)
  set_target_properties(sphfem_mpi PROPERTIES EXPORT_NAME mpi)
  target_link_libraries(sphfem_mpi INTERFACE sphfem MPI::MPI_CXX)
  file(GLOB _sphfem_mpi_headers CONFIGURE_DEPENDS
       RELATIVE "${PROJECT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/include/sphfem/mpi/*.hpp")
  target_sources(sphfem_mpi INTERFACE
    FILE_SET HEADERS BASE_DIRS "${PROJECT_SOURCE_DIR}/include" FILES ${_sphfem_mpi_headers})
  # What the tests pass mpirun to start more ranks than cores.
  set(SPHFEM_MPIEXEC_OVERSUBSCRIBE "")
  if(MPI_CXX_LIBRARY_VERSION_STRING MATCHES "Open MPI")
    set(SPHFEM_MPIEXEC_OVERSUBSCRIBE "--oversubscribe")
  endif()
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS sphfem EXPORT sphfemTargets FILE_SET HEADERS)
install(EXPORT sphfemTargets NAMESPACE sphfem::
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/sphfem)
if(TARGET sphfem_mpi)
  # A file of its own: the package config loads it only where the consumer has MPI.
  install(TARGETS sphfem_mpi EXPORT sphfemMpiTargets FILE_SET HEADERS)
  install(EXPORT sphfemMpiTargets NAMESPACE sphfem::
          DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/sphfem)
endif()
configure_package_config_file(cmake/sphfemConfig.cmake.in
  "${PROJECT_BINARY_DIR}/sphfemConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/sphfem)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/sphfemConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES "${PROJECT_BINARY_DIR}/sphfemConfig.cmake"
              "${PROJECT_BINARY_DIR}/sphfemConfigVersion.cmake"
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/sphfem)

# ---- our own targets: warnings and OpenMP live here, never on the library ----
if(SPHFEM_BUILD_TESTS OR SPHFEM_BUILD_EXAMPLES OR SPHFEM_BUILD_BENCHMARKS)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
  add_library(sphfem_dev INTERFACE)
  target_link_libraries(sphfem_dev INTERFACE sphfem::sphfem OpenMP::OpenMP_CXX)
  target_compile_options(sphfem_dev INTERFACE -Wall -Wextra -Wpedantic -Werror)
  target_compile_definitions(sphfem_dev INTERFACE
    SPHFEM_DATA_DIR="${SPHFEM_DATA_DIR}"
    SPHFEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

if(SPHFEM_BUILD_TESTS)
  enable_testing()
  # Every header compiles on its own (one generated TU per header).
  set_target_properties(sphfem PROPERTIES VERIFY_INTERFACE_HEADER_SETS ON)
  if(TARGET sphfem_mpi)
    set_target_properties(sphfem_mpi PROPERTIES VERIFY_INTERFACE_HEADER_SETS ON)
  endif()
  add_subdirectory(tests)
endif()
if(SPHFEM_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(SPHFEM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
