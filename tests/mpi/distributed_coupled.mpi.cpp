// The coupled system on MPI ranks against the single-process one (run under mpirun
// with 1, 2 and 4 ranks: tests/mpi/tests.cmake). A water layer at rest on an elastic
// plate that spans the tank floor, the slabs cut across the plate: every rank holds
// contact particles, and those beside a cut are halo copies on the next rank, so the
// contact impulse must reach owned particles and copies alike. Rank 0 runs the
// single-process system and compares every few steps.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <vector>

#include <sphfem/contact.hpp>
#include <sphfem/fem.hpp>
#include <sphfem/io/checkpoint.hpp>
#include <sphfem/mpi/checkpoint.hpp>
#include <sphfem/mpi/distributed_coupled.hpp>
#include <sphfem/sph.hpp>

#include "doctest_mpi_main.hpp"
#include "same_bits.hpp"

using namespace sphfem;
using S = Space2d;
using V = S::Vector;
using FluidT = sph::Fluid<S>;
using Plate = fem::Solver<S, fem::Q4Eas<S>, fem::WilsonTheta, fem::RayleighModal>;

namespace {

int world_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}
int world_size() {
  int n = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}

// Water W × H at rest on a plate W × t clamped at both ends (the floor of the tank).
struct Scene {
  double g = 9.81, W = 1.0, H = 0.5, t = 0.05, dx = 0.025;
  sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(9.81, 0.5), .gamma = 7};
  sph::FluidParams<S> params{.h = 1.33 * 0.025, .dx = 0.025, .gravity = V(0, -9.81),
                             .tank = {.box = Box<S>{V(0, -0.15), V(1.0, 1.0)}}};
  FluidT::Models models{};
  Scene() {
    models.eos = eos;
    models.viscosity = sph::Monaghan{.alpha = 1, .beta = 0.2};
    models.xsph = sph::XSPH{.eps = 0.05};
  }
  [[nodiscard]] sph::Particles<S> water() const { return sph::water_block(Box<S>{V(0, 0), V(W, H)}, dx, eos, g); }
  // A soft plate (E = 50 MPa), so that it sags and rings under the water within the run.
  [[nodiscard]] Plate plate() const {
    const fem::Rectangle<S> r{.origin = V(0, -t), .width = W, .height = t, .nx = 20, .ny = 2};
    fem::Constraints<S> c;
    c.clamp(r.edge_nodes(fem::Edge::left)).clamp(r.edge_nodes(fem::Edge::right));
    fem::Structure<S, fem::Q4Eas<S>> st(fem::make_rectangle(r), {.E = 50e6, .nu = 0.3, .rho = 1200}, c);
    return Plate(std::move(st), fem::WilsonTheta{}, fem::RayleighModal{.zeta = 0.05});
  }
};

struct Deviation {
  double x = 0, v = 0, plate = 0;
  [[nodiscard]] double worst() const { return std::max({x, v, plate}); }
};

}  // namespace

TEST_CASE("A plate under water, cut across by the slabs: the coupled system on the ranks equals one process") {
  const Scene scene;
  const bool root = world_rank() == 0;
  mpi::Decomposition dec;
  dec.axis = 0;  // across the plate
  dec.balance = mpi::Balance::count;
  mpi::DistributedFluid<FluidT> fluid(MPI_COMM_WORLD, root ? scene.water() : sph::Particles<S>(0), scene.params,
                                      scene.models, dec);
  Plate plate = scene.plate();
  mpi::DistributedCoupledSystem<FluidT, Plate> sys(fluid, plate);
  sys.set_structure_load(plate.structure().body_force(V(0, -scene.g)));
  const Index mid = plate.nearest_node(V(0.5, -0.5 * scene.t));

  // The single process, stepped on rank 0 only (the plate is built everywhere: it is small).
  std::optional<FluidT> ref_fluid;
  Plate ref_plate = scene.plate();
  std::optional<contact::CoupledSystem<FluidT, Plate>> ref;
  if (root) {
    const auto& m = scene.models;
    ref_fluid.emplace(scene.water(), scene.params, m.eos, m.viscosity, m.xsph);
    ref.emplace(*ref_fluid, ref_plate);
    ref->set_structure_load(ref_plate.structure().body_force(V(0, -scene.g)));
  }
  const double dt = 0.25 * scene.params.h / scene.eos.c0;
  const double speed = std::sqrt(scene.g * scene.H);
  Deviation worst;
  double per_step = 0, last = 0, peak_sag = 0;
  long long contact_steps = 0;
  const int steps = 600, every = 20;
  for (int k = 1; k <= steps; ++k) {
    const auto rec = sys.step(dt);
    contact_steps += rec.contacts > 0;
    CHECK(rec.particles_inside == 0);
    if (root) {
      const auto r = ref->step(dt);
      // The same contact set size, step by step: a missed candidate changes it first.
      CHECK(r.contacts == rec.contacts);
      peak_sag = std::max(peak_sag, -ref_plate.node_displacement(mid).y());
    }
    if (k % every != 0) continue;
    const sph::Particles<S> all = fluid.gather(0);
    if (!root) continue;
    const auto& rp = ref_fluid->particles();
    std::vector<Index> at(static_cast<std::size_t>(rp.size()), -1);
    for (Index i = 0; i < rp.size(); ++i) at[static_cast<std::size_t>(rp.id()[i])] = i;
    REQUIRE(all.size() == rp.size());
    Deviation d;
    for (Index j = 0; j < all.size(); ++j) {
      const Index i = at[static_cast<std::size_t>(all.id()[j])];
      d.x = std::max(d.x, (all.x().col(j) - rp.x().col(i)).norm() / scene.dx);
      d.v = std::max(d.v, (all.v().col(j) - rp.v().col(i)).norm() / speed);
    }
    d.plate = (plate.displacement() - ref_plate.displacement()).cwiseAbs().maxCoeff() / scene.t;
    worst.x = std::max(worst.x, d.x), worst.v = std::max(worst.v, d.v), worst.plate = std::max(worst.plate, d.plate);
    per_step = std::max(per_step, (d.worst() - last) / every);
    last = d.worst();
  }
  if (root) {
    std::printf("immersed plate, %d steps (%lld with contact), peak mid-span sag %.3g m: largest deviation x %.3g dx, "
                "v %.3g sqrt(gH), plate %.3g t; largest growth per step %.3g\n",
                steps, contact_steps, peak_sag, worst.x, worst.v, worst.plate, per_step);
    CHECK(contact_steps == steps);
    CHECK(peak_sag > 1e-4);
    // The fluid's own bound: round-off per step, not a missed impulse.
    CHECK(per_step < 1e-12);
  }
}

TEST_CASE("A coupled run resumed from per-rank checkpoints (fluid, plate, driver) equals the uninterrupted run bit for bit") {
  namespace fs = std::filesystem;
  const Scene scene;
  const bool root = world_rank() == 0;
  mpi::Decomposition dec;
  dec.axis = 0;
  dec.balance = mpi::Balance::count;
  const fs::path dir = fs::temp_directory_path() / ("sphfem_mpi_coupled_checkpoint_np" + std::to_string(world_size()));
  if (root) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  const std::uint64_t hash = 0xc0de;
  const double dt = 0.25 * scene.params.h / scene.eos.c0;
  const sph::Particles<S> share = root ? scene.water() : sph::Particles<S>(0);
  // A system as a run builds it: the fluid's share, the plate, the driver and its load.
  struct Run {
    mpi::DistributedFluid<FluidT> fluid;
    Plate plate;
    mpi::DistributedCoupledSystem<FluidT, Plate> sys;
    Run(const Scene& sc, const sph::Particles<S>& p, const mpi::Decomposition& d)
        : fluid(MPI_COMM_WORLD, p, sc.params, sc.models, d), plate(sc.plate()), sys(fluid, plate) {
      sys.set_structure_load(plate.structure().body_force(V(0, -sc.g)));
    }
  };
  // 150 steps, a checkpoint, 150 more; then a second system resumed from the checkpoint.
  // Both halves have contact on every step (the water rests on the plate throughout).
  Run a(scene, share, dec);
  for (int k = 0; k < 150; ++k) a.sys.step(dt);
  mpi::write_checkpoints(dir / "coupled", a.fluid, hash, a.plate, a.sys);
  long long contacts = 0;
  for (int k = 0; k < 150; ++k) contacts += a.sys.step(dt).contacts > 0;
  const sph::Particles<S> whole = a.fluid.gather(0);

  Run b(scene, share, dec);
  mpi::read_checkpoints(dir / "coupled", b.fluid, hash, b.plate, b.sys);
  CHECK(b.fluid.step_count() == 150);
  for (int k = 0; k < 150; ++k) b.sys.step(dt);
  const sph::Particles<S> resumed = b.fluid.gather(0);
  CHECK(contacts == 150);
  CHECK(b.fluid.time() == a.fluid.time());
  // The plate is replicated: every rank's copy must match.
  CHECK(b.plate.displacement() == a.plate.displacement());
  CHECK(b.plate.velocity() == a.plate.velocity());
  CHECK(b.sys.transferred_energy() == a.sys.transferred_energy());
  if (root) {
    REQUIRE(resumed.size() == whole.size());
    const bool same = same_bits(resumed, whole);
    CHECK(same);
    std::printf("coupled checkpoint, %d rank(s): resumed at step 150, fluid and plate equal bit for bit at step 300: "
                "%s\n",
                world_size(), same && b.plate.displacement() == a.plate.displacement() ? "yes" : "no");
  }
  // A checkpoint of the fluid alone is refused when the plate and driver are asked for,
  // and one with them is refused when only the fluid is: on every rank, before a step.
  mpi::write_checkpoints(dir / "fluid_only", a.fluid, hash);
  Run c(scene, share, dec);
  CHECK_THROWS_AS(mpi::read_checkpoints(dir / "fluid_only", c.fluid, hash, c.plate, c.sys), io::CheckpointError);
  Run d(scene, share, dec);
  CHECK_THROWS_WITH_AS(mpi::read_checkpoints(dir / "coupled", d.fluid, hash), doctest::Contains("left unread"),
                       io::CheckpointError);
  MPI_Barrier(MPI_COMM_WORLD);
  if (root) fs::remove_all(dir);
}
