#pragma once
/// \file
/// sphfem-run on MPI ranks (built where CMake finds MPI): the launch policy
/// `Distributed` of runner.hpp's `march`, and `run_distributed`. The fluid is an
/// `mpi::DistributedFluid` (slabs with a halo, docs/distributed.md); a structure is
/// replicated on every rank (`mpi::DistributedCoupledSystem`). Rank 0, the root,
/// reads the probes on the particles gathered near them, follows the particles near
/// the plates for the crossing detector, and writes the CSVs, the structure frames,
/// summary.json and the progress lines. Every rank writes its piece of each fluid
/// frame (`mpi::FrameWriter`: `.pvtu` of `.vtu` pieces with rho, p, v, id and rank).
/// A moving tank's gravity work, the solids' loads and their crossings are sums over
/// the ranks (`DistributedFluid`). Checkpoints are one file per rank, resumed on the
/// same rank count. Not distributed, and refused before any work: the Verlet fluid
/// integrator, which keeps per-particle state between steps (`run_distributed`).

#include <span>
#include <stdexcept>
#include <string>

#include <sphfem/mpi/distributed_coupled.hpp>
#include <sphfem/mpi/frames.hpp>

#include "runner.hpp"

namespace sphfem_run {

namespace detail {

/// The fluid frames on ranks: every rank's piece, then the root's `.pvtu` and series.
class DistributedFrames {
 public:
  DistributedFrames(const fs::path& dir, const std::string& leaf, const fs::path& pvd) : writer_(dir, leaf, 1.0, pvd) {}
  /// Writes the current state as the next frame (collective).
  template <class Fluid>
  void write(const Fluid& fluid, long long) {
    writer_.write(fluid);
  }
  /// Writes or reads (`Ar::loading`) the series so far.
  template <class Ar>
  void serialize(Ar& ar) {
    ar(writer_);
  }

 private:
  sphfem::mpi::FrameWriter writer_;
};

/// Particles in the shape `CrossingDetector::observe` reads a fluid.
struct ParticleView {
  const sph::Particles<S>& p;
  [[nodiscard]] const sph::Particles<S>& particles() const { return p; }
};

}  // namespace detail

/// The launch policy of a run on the ranks of MPI_COMM_WORLD (see the file comment).
struct Distributed {
  static constexpr bool distributed = true;
  template <class Fluid>
  using Handle = sphfem::mpi::DistributedFluid<Fluid>;
  /// The coupled system of an `sph::Fluid` type and a structure's solver.
  template <class Fluid, class Solver>
  using Coupled = sphfem::mpi::DistributedCoupledSystem<Fluid, Solver>;
  using Frames = detail::DistributedFrames;

  /// The fluid over `water` (every rank builds it; rank 0's is handed out), cut into
  /// slabs or by bisection and rebalanced by count or by measured work as `o` says.
  /// Collective.
  template <class Fluid>
  static Handle<Fluid> make(sph::Particles<S> water, const sph::FluidParams<S>& params, const typename Fluid::Models& m,
                            const RunOptions& o) {
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    sphfem::mpi::Decomposition d;
    d.balance = o.balance_by_count ? sphfem::mpi::Balance::count : sphfem::mpi::Balance::work;
    d.cuts = o.bisection ? sphfem::mpi::Cuts::bisection : sphfem::mpi::Cuts::slabs;
    return Handle<Fluid>(MPI_COMM_WORLD, rank == 0 ? std::move(water) : sph::Particles<S>(0), params, m, d);
  }
  template <class H>
  static bool root(const H& h) { return h.rank() == 0; }
  /// This rank's checkpoint in `dir`.
  template <class H>
  static fs::path checkpoint_file(const H& h, const fs::path& dir) { return checkpoint_path(dir, true, h.rank()); }
  template <class H>
  static const auto& local(const H& h) { return h.local(); }
  /// Particles over every rank (collective).
  template <class H>
  static long long count(const H& h) { return h.count(); }
  /// The particles inside `boxes`, on the root (collective).
  template <class H>
  static sph::Particles<S> near(const H& h, std::span<const sphfem::Box<S>> boxes) { return h.gather_in(boxes, 0); }
  /// Stops every rank when any rank's `failure` is not empty (collective).
  template <class H>
  static void agree(const H& h, const std::string& failure) { h.agree_or_throw(failure); }
  /// The largest of the ranks' `value` (collective).
  template <class H>
  static int most(const H& h, int value) { return h.max(value); }
  static Frames frames(const fs::path& dir, const std::string& leaf, const fs::path& pvd) { return Frames(dir, leaf, pvd); }
  /// `crossing.observe` on the root, on the particles within 3 dx of the structure's
  /// bounding box: one step's motion (< dx) cannot bring another particle across
  /// or inside it. Collective; the other ranks report nothing.
  template <class H, class Structure>
  static auto observe(ct::CrossingDetector<S>& crossing, const H& h, const Structure& structure, double dx) {
    sphfem::Box<S> region{V::Constant(std::numeric_limits<double>::infinity()),
                          V::Constant(-std::numeric_limits<double>::infinity())};
    for (Index q = 0; q < structure.num_nodes(); ++q) {
      region.lo = region.lo.cwiseMin(structure.node_position(q));
      region.hi = region.hi.cwiseMax(structure.node_position(q));
    }
    region.lo.array() -= 3 * dx;
    region.hi.array() += 3 * dx;
    const sph::Particles<S> near = h.gather_in(region, 0);
    using Report = decltype(crossing.observe(detail::ParticleView{near}, structure));
    return root(h) ? crossing.observe(detail::ParticleView{near}, structure) : Report{};
  }
  /// The ranks, halo traffic, exchange time and imbalance into `r` (collective).
  template <class H>
  static void finish(const H& h, RunResult& r) {
    const sphfem::mpi::ExchangeStats& st = h.stats();
    const double steps = static_cast<double>(std::max<long long>(1, st.exchanges));
    r.ranks = h.ranks();
    r.halo_bytes_per_step = h.sum(static_cast<double>(st.bytes_sent)) / steps;
    r.exchange_s_per_step = h.sum(st.exchange_s) / h.ranks() / steps;
    const double most = h.max(st.compute_s), all = h.sum(st.compute_s);
    r.load_imbalance = all > 0 ? most / (all / h.ranks()) - 1 : 0;
    r.halo_particles_max = h.max(static_cast<long long>(st.halo));
    r.rebalances = st.rebalances;
  }
};

template <class C>
RunResult run_distributed(const sc::Scene& s, const RunOptions& o) {
  if constexpr (!C::FluidIntegrator::stateless) {
    throw std::invalid_argument(sphfem::detail::cat(
        "sphfem-run: configuration ", C::name,
        " integrates the fluid with Verlet, which keeps per-particle state between steps and is not distributed; "
        "run it without mpirun, or set numerics.fluid_integrator to \"leapfrog\""));
  } else {
    return run_with<C, Distributed>(s, o);
  }
}

}  // namespace sphfem_run
