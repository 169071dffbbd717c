// Example 08: the dam break on MPI ranks (sphfem::mpi, built where MPI is found).
// Run it under mpirun: `mpirun -np 2 08_mpi_dam_break --dim 2`. It runs the column
// 1 x 2 m in a 4 x 3 m tank (3-D: 0.5 m deep, free-slip side walls), prints what the
// decomposition costs (halo particles, bytes and exchange time per step, the load
// imbalance) and writes one row of those figures to `scaling.csv`, complete or
// absent. docs/distributed.md gathers the rows and projects them to a cluster.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include <sphfem/io/atomic_file.hpp>
#include <sphfem/mpi/distributed_fluid.hpp>
#include <sphfem/mpi/frames.hpp>
#include <sphfem/sph.hpp>

#include "../common/cli.hpp"
#include "../common/mpi_main.hpp"

namespace fs = std::filesystem;
using namespace sphfem;

namespace {

struct Options {
  fs::path out = "out/08_mpi_dam_break";
  bool quick = false;
  int dim = 2;
  double dx = 0;       // m; 0: 0.01 (2-D), 0.02 (3-D); --quick: 0.04 (2-D), 0.08 (3-D)
  int steps = 0;       // 0: 2 000 (2-D), 200 (3-D); --quick: 200
  int threads = 0;     // per rank; 0: OpenMP default
  std::string balance = "work";
  std::string cuts = "slabs";  // or "bisection"
  double fps = 0;      // frames per simulated second (0: none)
};

/// Runs the scene and prints and writes the figures on rank 0; returns the exit status.
template <class S>
int run(const Options& o, int rank, int ranks) {
  using V = typename S::Vector;
  const double g = 9.81, depth = 0.5;
  const double dx = o.dx > 0 ? o.dx : (S::dim == 2 ? (o.quick ? 0.04 : 0.01) : (o.quick ? 0.08 : 0.02));
  const int steps = o.steps > 0 ? o.steps : (o.quick ? 200 : (S::dim == 2 ? 2000 : 200));
  V lo = V::Zero(), col = V::Zero(), top = V::Zero(), gv = V::Zero();
  col[0] = 1, col[S::dim - 1] = 2;
  top[0] = 4, top[S::dim - 1] = 3;
  if constexpr (S::dim == 3) col[1] = depth, top[1] = depth;
  gv[S::dim - 1] = -g;
  const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(g, 2.0), .gamma = 7};
  sph::FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .gravity = gv, .tank = {.box = Box<S>{lo, top}}};
  using FluidT = sph::Fluid<S>;
  typename FluidT::Models models{};
  models.eos = eos;
  models.viscosity = sph::Monaghan{.alpha = 1, .beta = 0.2};
  models.xsph = sph::XSPH{.eps = 0.05};
  mpi::Decomposition dec;
  dec.balance = o.balance == "count" ? mpi::Balance::count : mpi::Balance::work;
  dec.cuts = o.cuts == "bisection" ? mpi::Cuts::bisection : mpi::Cuts::slabs;
  // Rank 0 builds the column; the constructor hands every particle to its owner.
  sph::Particles<S> share = rank == 0 ? sph::water_block(Box<S>{lo, col}, dx, eos, g) : sph::Particles<S>(0);
  mpi::DistributedFluid<FluidT> fluid(MPI_COMM_WORLD, std::move(share), params, models, dec);
  const long long n = fluid.count();
  const double mass0 = fluid.total_mass();
  if (rank == 0)
    std::cout << "08_mpi_dam_break: " << S::dim << "-D, " << n << " particles, dx = " << dx << " m, " << ranks
              << " rank(s) x " << num_threads() << " thread(s), "
              << (fluid.axis() >= 0 ? "slabs along axis " + std::to_string(fluid.axis()) : std::string("bisection")) << ", halo "
              << fluid.halo_width() << " m, balance by " << o.balance << ", " << steps << " steps\n";
  fs::create_directories(o.out);
  mpi::FrameWriter frames(o.out, "particles", o.fps);  // ParaView: open particles.pvd
  frames.maybe_write(fluid);
  MPI_Barrier(MPI_COMM_WORLD);
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) {
    fluid.step_adaptive();
    frames.maybe_write(fluid);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const mpi::ExchangeStats& st = fluid.stats();
  // The figures over the ranks: halo and bytes per step, exchange share, imbalance.
  const double halo_sum = fluid.sum(static_cast<double>(st.halo)), halo_max = fluid.max(static_cast<double>(st.halo));
  const double bytes = fluid.sum(static_cast<double>(st.bytes_sent));
  const double exch = fluid.max(st.exchange_s), comp_max = fluid.max(st.compute_s), comp_sum = fluid.sum(st.compute_s);
  const double exch_local = fluid.max(st.exchange_s - st.exchange_mpi_s);
  const int rebalances = fluid.max(st.rebalances);
  const double imbalance = comp_sum > 0 ? comp_max / (comp_sum / ranks) - 1 : 0;
  const double mass_error = std::abs(fluid.total_mass() - mass0) / mass0;
  const long long n_end = fluid.count();
  if (rank != 0) return n_end == n ? 0 : 1;
  const double rate = static_cast<double>(n) * steps / wall;
  std::printf("08_mpi_dam_break: t = %.4f s after %d steps, wall %.2f s, %.3g M particle-steps/s\n", fluid.time(), steps,
              wall, rate / 1e6);
  std::printf("  halo per rank: mean %.0f, max %.0f particles (%.1f %% of the owned mean); %.3g bytes sent per step in all\n",
              halo_sum / ranks, halo_max, 100.0 * halo_sum / static_cast<double>(n), bytes / steps);
  std::printf("  exchange %.3g ms per step on the slowest rank (%.1f %% of the wall time; %.3g ms of it packing and "
              "copying, the rest in MPI: transfer and waiting); compute imbalance %.1f %%; %d rebalance(s); mass drift %.2g\n",
              1e3 * exch / steps, 100.0 * exch / wall, 1e3 * exch_local / steps, 100.0 * imbalance, rebalances, mass_error);
  io::write_atomically(o.out / "scaling.csv", [&](std::ostream& f) {
    f << "dim,ranks,threads_per_rank,particles,steps,wall_s,particle_steps_per_s,halo_mean,halo_max,bytes_per_step,"
         "exchange_ms_per_step,exchange_local_ms_per_step,exchange_fraction,imbalance,rebalances,cuts\n";
    f << S::dim << ',' << ranks << ',' << num_threads() << ',' << n << ',' << steps << ',' << wall << ',' << rate << ','
      << halo_sum / ranks << ',' << halo_max << ',' << bytes / steps << ',' << 1e3 * exch / steps << ','
      << 1e3 * exch_local / steps << ',' << exch / wall << ',' << imbalance << ',' << rebalances << ',' << o.cuts << '\n';
  });
  // The masses travel unchanged; only the order of the sum changes with the regions.
  const double sum_roundoff = 4.0 * static_cast<double>(n) * std::numeric_limits<double>::epsilon();
  if (n_end != n || mass_error > sum_roundoff) {
    std::cerr << "08_mpi_dam_break: particles or mass not conserved (" << n_end << " of " << n << ", mass drift "
              << mass_error << ")\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"The dam break on MPI ranks: column 1 x 2 m in a 4 x 3 m tank (3-D: 0.5 m deep)."};
  app.option_defaults()->always_capture_default();
  app.add_flag("--quick", o.quick, "a coarse column (dx 0.04 m in 2-D, 0.08 m in 3-D) for 200 steps");
  app.add_option("--out", o.out, "output folder (scaling.csv)");
  app.add_option("--dim", o.dim, "2 or 3")->check(CLI::IsMember({2, 3}));
  app.add_option("--dx", o.dx, "particle spacing, m (0: 0.01 in 2-D, 0.02 in 3-D)")->check(examples::in_range(0, 1));
  app.add_option("--steps", o.steps, "steps (0: 2000 in 2-D, 200 in 3-D)")->check(CLI::Range(0, 100000000));
  app.add_option("--threads", o.threads, "OpenMP threads per rank (0: default)")->check(CLI::Range(0, 1024));
  app.add_option("--frames-per-second", o.fps, "particle frames per simulated second (0: none; pieces per rank, .pvtu, .pvd)")
      ->check(examples::in_range(0, 1e6));
  app.add_option("--balance", o.balance, "rebalance the regions by measured work or by particle count")
      ->check(CLI::IsMember({"work", "count"}));
  app.add_option("--cuts", o.cuts, "cut space into slabs along the longest axis or by recursive bisection")
      ->check(CLI::IsMember({"slabs", "bisection"}));
  return examples::mpi_main(argc, argv, app, [&](int rank, int ranks) {
    if (o.threads > 0) set_num_threads(o.threads);
    return o.dim == 2 ? run<Space2d>(o, rank, ranks) : run<Space3d>(o, rank, ranks);
  });
}
