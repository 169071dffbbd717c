#pragma once
/// \file
/// Checkpoints of a fluid on MPI ranks: one file per rank, `STEM.rRRRRRR.ckpt`
/// (sphfem/io/checkpoint.hpp's format, written atomically), holding that rank's share
/// (`DistributedFluid::serialize`) and, after it, the rank's copies of whatever else
/// the run carries (for the coupled system on ranks: the structure's solver, then
/// `DistributedCoupledSystem`). Resumed on the same rank count, each rank reading its
/// own file.

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <sphfem/io/checkpoint.hpp>
#include <sphfem/mpi/distributed_fluid.hpp>

namespace sphfem::mpi {

/// The checkpoint file of `rank` for `stem` (a path without extension).
[[nodiscard]] inline std::filesystem::path checkpoint_file(const std::filesystem::path& stem, int rank) {
  std::string r = std::to_string(rank);
  r.insert(0, r.size() < 6 ? 6 - r.size() : 0, '0');
  return std::filesystem::path(stem.string() + ".r" + r + ".ckpt");
}

/// Every rank writes its share of `fluid`, then its copy of each of `parts` (classes
/// with `serialize(Ar&)`, in the order given; for a coupled run `sys.structure(), sys`),
/// to `checkpoint_file(stem, rank)` for the scene with hash `scene_hash` (collective).
/// Throws `std::runtime_error` on every rank when any rank's file could not be written
/// (the previous checkpoints then stay).
template <class D, class... Parts>
void write_checkpoints(const std::filesystem::path& stem, D& fluid, std::uint64_t scene_hash, Parts&... parts) {
  std::string failure;
  try {
    io::CheckpointWriter ar;
    ar(fluid, parts...);
    io::write_checkpoint(checkpoint_file(stem, fluid.rank()), scene_hash, ar.bytes());
  } catch (const std::exception& e) {
    failure = e.what();
  }
  int bad = failure.empty() ? 0 : 1;
  detail::check(MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_INT, MPI_MAX, fluid.communicator()), "MPI_Allreduce");
  if (bad)
    throw std::runtime_error(failure.empty() ? "sphfem::mpi::write_checkpoints: another rank could not write its checkpoint"
                                             : failure);
}

/// Every rank reads its share of `fluid` and its copies of `parts` back from
/// `checkpoint_file(stem, rank)` (collective; `fluid` and `parts` built from the same
/// scene on the same rank count, `parts` in the order they were written). Throws
/// `io::CheckpointError` on every rank (the failing rank's message) when any rank's
/// file is missing, corrupt, of another scene or version, of another rank, or holds
/// other parts than those given.
template <class D, class... Parts>
void read_checkpoints(const std::filesystem::path& stem, D& fluid, std::uint64_t scene_hash, Parts&... parts) {
  std::string failure;
  std::string bytes;
  try {
    bytes = io::read_checkpoint(checkpoint_file(stem, fluid.rank()), scene_hash);
  } catch (const std::exception& e) {
    failure = e.what();
  }
  // Every rank learns whether all files could be read, then whether all could be decoded.
  int first_bad = failure.empty() ? fluid.ranks() : fluid.rank();
  detail::check(MPI_Allreduce(MPI_IN_PLACE, &first_bad, 1, MPI_INT, MPI_MIN, fluid.communicator()), "MPI_Allreduce");
  if (first_bad == fluid.ranks()) {
    io::CheckpointReader ar(bytes, checkpoint_file(stem, fluid.rank()));
    try {
      ar(fluid, parts...);
      ar.finish();
    } catch (const std::exception& e) {
      failure = e.what();
      first_bad = fluid.rank();
    }
    detail::check(MPI_Allreduce(MPI_IN_PLACE, &first_bad, 1, MPI_INT, MPI_MIN, fluid.communicator()), "MPI_Allreduce");
    if (first_bad == fluid.ranks()) return;
  }
  int len = static_cast<int>(failure.size());
  detail::check(MPI_Bcast(&len, 1, MPI_INT, first_bad, fluid.communicator()), "MPI_Bcast");
  failure.resize(static_cast<std::size_t>(len));
  detail::check(MPI_Bcast(failure.data(), len, MPI_CHAR, first_bad, fluid.communicator()), "MPI_Bcast");
  throw io::CheckpointError(failure);
}

}  // namespace sphfem::mpi
