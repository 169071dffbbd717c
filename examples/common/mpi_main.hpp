#pragma once
// The frame of an MPI example's main(): MPI_Init, the command line (CLI11; rank 0
// prints help and errors), the run, MPI_Finalize. Include after an sphfem/mpi header,
// which brings <mpi.h> without its C++ bindings.
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

namespace examples {

/// Initialises MPI, parses `app` and returns `run(rank, ranks)`'s exit status; a parse
/// error or `--help` ends every rank (rank 0 prints), an exception is printed and gives
/// status 1. MPI is finalised on every path.
template <class Run>
int mpi_main(int argc, char** argv, CLI::App& app, Run&& run) {
  MPI_Init(&argc, &argv);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  int status = 0;
  try {
    app.parse(argc, argv);
    status = run(rank, ranks);
  } catch (const CLI::ParseError& e) {
    status = rank == 0 ? app.exit(e) : (e.get_exit_code() != 0 ? 1 : 0);
  } catch (const std::exception& e) {
    std::cerr << e.what() << '\n';
    status = 1;
  }
  MPI_Finalize();
  return status;
}

}  // namespace examples
