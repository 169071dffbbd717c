// The fluid on MPI ranks against the single-process fluid (run under mpirun with 1,
// 2 and 4 ranks: tests/mpi/tests.cmake). Rank 0 runs the single-process reference
// and compares the gathered state with it every few steps.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <vector>

#include <sphfem/mpi/checkpoint.hpp>
#include <sphfem/mpi/distributed_coupled.hpp>
#include <sphfem/mpi/distributed_fluid.hpp>
#include <sphfem/sph.hpp>

#include "doctest_mpi_main.hpp"
#include "same_bits.hpp"

using namespace sphfem;

namespace {

int world_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}
int world_size() {
  int r = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &r);
  return r;
}

/// A dam break: column `w × 1.5 w` in a `4 w × 2.5 w` tank (3-D: `depth` deep), dx = w / `per_width`.
template <class S>
struct Scene {
  using V = typename S::Vector;
  double w = 0.4, dx = 0.02, g = 9.81;
  sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(9.81, 0.6), .gamma = 7};
  sph::FluidParams<S> params;
  sph::Particles<S> water;
  explicit Scene(sph::WallModel walls = sph::WallModel::mirror, double depth = 0.08) {
    V lo = V::Zero(), hi = V::Zero(), top = V::Zero(), g_vec = V::Zero();
    hi[0] = w, hi[S::dim - 1] = 1.5 * w;
    top[0] = 4 * w, top[S::dim - 1] = 2.5 * w;
    if constexpr (S::dim == 3) hi[1] = depth, top[1] = depth;
    g_vec[S::dim - 1] = -g;
    params = sph::FluidParams<S>{.h = 1.33 * dx, .dx = dx, .gravity = g_vec, .tank = {.box = Box<S>{lo, top}}};
    params.wall_model = walls;
    water = sph::water_block(Box<S>{lo, hi}, dx, eos, g);
  }
};

using mpi::name;
constexpr mpi::Cuts both_cuts[] = {mpi::Cuts::slabs, mpi::Cuts::bisection};
/// A decomposition cut as `cuts`, rebalanced by count (deterministic).
mpi::Decomposition by_count(mpi::Cuts cuts) {
  mpi::Decomposition dec;
  dec.cuts = cuts;
  dec.balance = mpi::Balance::count;
  return dec;
}

using Fluid2 = sph::Fluid<Space2d>;
using Fluid3 = sph::Fluid<Space3d>;

// The contact exchange runs on the gathered neighbourhood of a structure: a fluid to
// the contact (its reads and writes), not one that steps.
static_assert(contact::ContactFluid<mpi::ContactNeighbourhood<Fluid2>> &&
              contact::ContactFluid<mpi::ContactNeighbourhood<Fluid3>>);
static_assert(!contact::CoupledFluid<mpi::ContactNeighbourhood<Fluid2>> && contact::CoupledFluid<Fluid2>);

template <class FluidT>
typename FluidT::Models models_of(const sph::Tait& eos) {
  typename FluidT::Models m{};
  m.eos = eos;
  m.viscosity = sph::Monaghan{.alpha = 1, .beta = 0.2};
  m.xsph = sph::XSPH{.eps = 0.05};
  return m;
}

/// Largest deviations of a gathered state from the reference (matched by id): position
/// over the tank's length, velocity over √(g H), density over ρ₀.
struct Deviation {
  double x = 0, v = 0, rho = 0;
  [[nodiscard]] double worst() const { return std::max({x, v, rho}); }
};

template <class S>
Deviation compare(const sph::Particles<S>& got, const sph::Particles<S>& ref, double length, double speed, double rho0) {
  Deviation d;
  Index unmatched = 0;
  std::vector<Index> at(static_cast<std::size_t>(ref.size()), -1);
  for (Index i = 0; i < ref.size(); ++i) at[static_cast<std::size_t>(ref.id()[i])] = i;
  for (Index k = 0; k < got.size(); ++k) {
    const Index i = at[static_cast<std::size_t>(got.id()[k])];
    if (i < 0) {
      ++unmatched;
      continue;
    }
    d.x = std::max(d.x, (got.x().col(k) - ref.x().col(i)).norm() / length);
    d.v = std::max(d.v, (got.v().col(k) - ref.v().col(i)).norm() / speed);
    d.rho = std::max(d.rho, std::abs(got.rho()[k] - ref.rho()[i]) / rho0);
  }
  CHECK(unmatched == 0);
  return d;
}

/// Runs the scene `steps` steps on the world's ranks and on one process (rank 0),
/// comparing every `every` steps. Returns the largest deviation of any comparison and
/// (through `per_step`) the largest one-step growth of the deviation.
template <class FluidT>
Deviation run_against_reference(Scene<typename FluidT::Space>& scene, int steps, int every,
                                const mpi::Decomposition& dec, double& per_step, mpi::ExchangeStats& stats) {
  using S = typename FluidT::Space;
  const auto models = models_of<FluidT>(scene.eos);
  const bool root = world_rank() == 0;
  sph::Particles<S> share = root ? scene.water : sph::Particles<S>(0);
  mpi::DistributedFluid<FluidT> dist(MPI_COMM_WORLD, share, scene.params, models, dec);
  std::optional<FluidT> ref;
  if (root) ref.emplace(scene.water, scene.params, models.eos, models.viscosity, models.xsph);
  const double length = 4 * scene.w, speed = std::sqrt(scene.g * 1.5 * scene.w), rho0 = scene.eos.rho0;
  Deviation worst;
  double last = 0;
  per_step = 0;
  for (int k = 1; k <= steps; ++k) {
    // The same step on both: the distributed global limit (the reference's own differs by round-off).
    const double dt = dist.stable_dt();
    dist.step(dt);
    if (root) ref->step(dt);
    if (k % every != 0 && k != steps) continue;
    const sph::Particles<S> all = dist.gather(0);
    double w = 0;
    if (root) {
      CHECK(all.size() == scene.water.size());
      bool each_once = true;
      for (Index i = 0; i < all.size(); ++i) each_once = each_once && all.id()[i] == i;
      CHECK(each_once);  // every particle once
      const Deviation d = compare(all, ref->particles(), length, speed, rho0);
      worst.x = std::max(worst.x, d.x), worst.v = std::max(worst.v, d.v), worst.rho = std::max(worst.rho, d.rho);
      w = d.worst();
      per_step = std::max(per_step, (w - last) / every);
      last = w;
    }
  }
  stats = dist.stats();
  return worst;
}

}  // namespace

TEST_CASE("The particles in a box, gathered from the ranks, are the single-process ones in id order") {
  using V = Space2d::Vector;
  Scene<Space2d> scene;
  const auto models = models_of<Fluid2>(scene.eos);
  const bool root = world_rank() == 0;
  mpi::DistributedFluid<Fluid2> dist(MPI_COMM_WORLD, root ? scene.water : sph::Particles<Space2d>(0), scene.params,
                                     models);
  Fluid2 ref(scene.water, scene.params, models.eos, models.viscosity, models.xsph);
  for (int k = 0; k < 20; ++k) {
    const double dt = dist.stable_dt();
    dist.step(dt);
    ref.step(dt);
  }
  // A box across every slab boundary: the lower 0.1 m of the column's spread.
  const Box<Space2d> box{V(0.05, 0.0), V(1.2, 0.1)};
  std::vector<double> xs;
  const sph::Particles<Space2d> everywhere = dist.gather_in(box, -1, &xs);
  const sph::Particles<Space2d> on_root = dist.gather_in(box, 0);
  CHECK(on_root.size() == (root ? everywhere.size() : 0));
  // The reference's particles in the box, by id, and their XSPH corrections.
  std::vector<Index> want;
  for (Index i = 0; i < ref.particles().size(); ++i)
    if (box.contains(ref.particles().x().col(i))) want.push_back(i);
  std::sort(want.begin(), want.end(), [&](Index a, Index b) { return ref.particles().id()[a] < ref.particles().id()[b]; });
  REQUIRE(everywhere.size() == static_cast<Index>(want.size()));
  REQUIRE(xs.size() == 2 * want.size());
  CHECK(everywhere.size() > 50);
  double dev = 0;
  bool ids = true;
  for (std::size_t k = 0; k < want.size(); ++k) {
    const Index i = want[k], j = static_cast<Index>(k);
    ids = ids && everywhere.id()[j] == ref.particles().id()[i];
    dev = std::max({dev, (everywhere.x().col(j) - ref.particles().x().col(i)).norm(),
                    (everywhere.v().col(j) - ref.particles().v().col(i)).norm(),
                    (Eigen::Map<const V>(xs.data() + 2 * k) - ref.xsph(i)).norm()});
  }
  CHECK(ids);
  // 20 steps on one rank are the single process's bits; on more, the fluid's round-off.
  if (world_size() == 1) CHECK(dev == 0);
  else CHECK(dev < 1e-12);
}

TEST_CASE("2-D dam break on the ranks equals the single-process run to round-off") {
 for (const mpi::Cuts cuts : both_cuts) {
  CAPTURE(name(cuts));
  Scene<Space2d> scene;
  mpi::Decomposition dec = by_count(cuts);
  dec.rebalance_every = 25;
  dec.rebalance_above = 0.05;
  double per_step = 0;
  mpi::ExchangeStats st;
  const Deviation d = run_against_reference<Fluid2>(scene, 1500, 25, dec, per_step, st);
  const long long migrated = [&] {
    long long m = st.migrated;
    MPI_Allreduce(MPI_IN_PLACE, &m, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
    return m;
  }();
  if (world_rank() == 0) {
    std::printf("2-D, %s, %d rank(s), 1500 steps: max deviation x %.3g, v %.3g, rho %.3g; largest growth per step %.3g; "
                "%lld migrations, %d rebalances on rank 0\n",
                name(cuts), world_size(), d.x, d.v, d.rho, per_step, migrated, st.rebalances);
    if (world_size() == 1) {
      // One rank is the single-process run itself.
      CHECK(d.worst() == 0.0);
    } else {
      CHECK(per_step <= 1e-12);
      CHECK(d.worst() <= 1e-9);
      CHECK(migrated > 0);
    }
  }
 }
}

TEST_CASE("Bisection cuts the column into boxes that share corners; every particle has one owner") {
  // The 2-D column is taller than wide: the first cut is across its height, the next
  // across each half's width, so 4 ranks hold 2 × 2 boxes and each exchanges with the
  // other three (the diagonal one through a corner).
  Scene<Space2d> scene;
  const auto models = models_of<Fluid2>(scene.eos);
  mpi::Decomposition dec;
  dec.cuts = mpi::Cuts::bisection;
  mpi::DistributedFluid<Fluid2> dist(MPI_COMM_WORLD, world_rank() == 0 ? scene.water : sph::Particles<Space2d>(0),
                                     scene.params, models, dec);
  CHECK(dist.axis() == -1);
  CHECK(dist.bounds().empty());
  CHECK(dist.count() == scene.water.size());
  // Each owned particle lies in this rank's region, and in no other's.
  const auto& p = dist.local().particles();
  bool in_own = true, in_other = false;
  for (Index i = 0; i < dist.owned(); ++i)
    for (int q = 0; q < dist.ranks(); ++q) {
      const Box<Space2d> b = dist.region(q);
      const bool in = (p.x().col(i).array() >= b.lo.array()).all() && (p.x().col(i).array() < b.hi.array()).all();
      if (q == dist.rank()) in_own = in_own && in;
      else in_other = in_other || in;
    }
  CHECK(in_own);
  CHECK_FALSE(in_other);
  if (world_size() == 4) {
    CHECK(dist.neighbours().size() == 3);
    const Box<Space2d> b = dist.region(dist.rank());
    // One finite side on each axis: a quarter of the plane.
    for (int c = 0; c < 2; ++c) CHECK(std::isfinite(b.lo[c]) != std::isfinite(b.hi[c]));
  }
  if (world_size() == 2) CHECK(dist.neighbours().size() == 1);
  CHECK_THROWS_WITH_AS(dist.region(world_size()), doctest::Contains("region: q must lie in"), std::invalid_argument);
  // A periodic axis is never cut: the local fluids wrap it themselves.
  sph::FluidParams<Space2d> periodic = scene.params;
  periodic.tank.walls[0] = periodic.tank.walls[1] = false;
  periodic.tank.periodic[0] = true;
  mpi::DistributedFluid<Fluid2> wrapped(MPI_COMM_WORLD, world_rank() == 0 ? scene.water : sph::Particles<Space2d>(0),
                                        periodic, models, dec);
  for (int q = 0; q < world_size(); ++q) {
    const Box<Space2d> b = wrapped.region(q);
    CHECK((std::isinf(b.lo[0]) && std::isinf(b.hi[0])));
  }
}

TEST_CASE("Fixed wall particles on the ranks equal the single-process run to round-off") {
 for (const mpi::Cuts cuts : both_cuts) {
  CAPTURE(name(cuts));
  Scene<Space2d> scene(sph::WallModel::fixed_particles);
  mpi::Decomposition dec = by_count(cuts);
  double per_step = 0;
  mpi::ExchangeStats st;
  const Deviation d = run_against_reference<Fluid2>(scene, 600, 25, dec, per_step, st);
  if (world_rank() == 0) {
    std::printf("2-D wall particles, %s, %d rank(s), 600 steps: max deviation %.3g, growth per step %.3g\n",
                name(cuts), world_size(), d.worst(), per_step);
    if (world_size() == 1) CHECK(d.worst() == 0.0);
    else CHECK(per_step <= 1e-12);
  }
 }
}

TEST_CASE("3-D dam break on the ranks equals the single-process run to round-off") {
  double halo[2] = {0, 0};
  for (const mpi::Cuts cuts : both_cuts) {
    CAPTURE(name(cuts));
    Scene<Space3d> scene(sph::WallModel::mirror, 0.08);
    mpi::Decomposition dec = by_count(cuts);
    double per_step = 0;
    mpi::ExchangeStats st;
    const Deviation d = run_against_reference<Fluid3>(scene, 300, 25, dec, per_step, st);
    double all = static_cast<double>(st.halo);
    MPI_Allreduce(MPI_IN_PLACE, &all, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    halo[cuts == mpi::Cuts::slabs ? 0 : 1] = all;
    if (world_rank() == 0) {
      std::printf("3-D, %s, %d rank(s), 300 steps: max deviation %.3g, growth per step %.3g, halo %.0f on all ranks\n",
                  name(cuts), world_size(), d.worst(), per_step, all);
      if (world_size() == 1) CHECK(d.worst() == 0.0);
      else CHECK(per_step <= 1e-12);
    }
  }
  // Four slabs of the 0.4 m column are narrower than the halo (0.13 m); four boxes of
  // it are not, and hold fewer copies.
  if (world_size() == 4) CHECK(halo[1] < halo[0]);
}

TEST_CASE("A moving tank's gravity work and a solid's loads, reduced over the ranks, equal one process's") {
  // The dam break with a step on the floor in the surge's path (within a halo of the
  // cuts on 2 and 4 ranks) and a frame acceleration that changes every step. With the
  // halo copies' pairs counted in the loads too, 2 and 4 ranks deviate by 0.63 and
  // 1.35 of the peak load. No particle crosses into the step here (sphfem-run's
  // step_and_plate test counts crossings on ranks).
  using V = Space2d::Vector;
 for (const mpi::Cuts cuts : both_cuts) {
  CAPTURE(name(cuts));
  Scene<Space2d> scene;
  scene.params.solids = {rectangle(Box<Space2d>{V(0.42, 0), V(0.52, 0.06)})};
  const auto models = models_of<Fluid2>(scene.eos);
  const bool root = world_rank() == 0;
  mpi::Decomposition dec = by_count(cuts);
  mpi::DistributedFluid<Fluid2> dist(MPI_COMM_WORLD, root ? scene.water : sph::Particles<Space2d>(0), scene.params,
                                     models, dec);
  std::optional<Fluid2> ref;
  if (root) ref.emplace(scene.water, scene.params, models.eos, models.viscosity, models.xsph);
  double load_dev = 0, load_peak = 0, work_dev = 0, work_peak = 0;
  long long crossings_dev = 0;
  for (int k = 1; k <= 800; ++k) {
    const double dt = dist.stable_dt();
    const V g(0.8 * std::sin(40.0 * dist.time()), -scene.g);
    dist.set_gravity(g);
    if (root) ref->set_gravity(g);
    dist.step(dt);
    if (root) ref->step(dt);
    if (k % 20 != 0) continue;
    const auto loads = dist.solid_loads();
    const double work = dist.gravity_work();
    const long long crossings = dist.solid_crossings();
    if (!root) continue;
    const auto want = ref->solid_loads();
    REQUIRE(loads.size() == 1);
    load_peak = std::max({load_peak, want[0].force.norm(), std::abs(want[0].moment)});
    load_dev = std::max({load_dev, (loads[0].force - want[0].force).norm(), std::abs(loads[0].moment - want[0].moment)});
    work_peak = std::max(work_peak, std::abs(ref->gravity_work()));
    work_dev = std::max(work_dev, std::abs(work - ref->gravity_work()));
    crossings_dev = std::max(crossings_dev, std::abs(crossings - ref->solid_crossings()));
  }
  if (root) {
    std::printf("moving tank and a solid, %s, %d rank(s), 800 steps: solid load deviation %.3g of its peak "
                "%.3g N/m, gravity work %.3g of its peak %.3g J/m, crossings %lld apart (%lld in one process)\n",
                name(cuts), world_size(), load_dev / load_peak, load_peak, work_dev / work_peak, work_peak, crossings_dev,
                ref->solid_crossings());
    CHECK(load_peak > 1.0);  // the surge reaches the step
    CHECK(work_peak > 0.0);
    if (world_size() == 1) {
      CHECK(load_dev == 0.0);
      CHECK(work_dev == 0.0);
    } else {
      CHECK(load_dev <= 1e-9 * load_peak);
      CHECK(work_dev <= 1e-12 * work_peak);
    }
    CHECK(crossings_dev == 0);
  }
 }
}

TEST_CASE("A solid's loads read just after the regions are recut equal one process's") {
  // The paper's column (0.2 x 0.4 m, dx = 10 mm) surging onto a step on the floor,
  // the regions checked every 25 steps at 5 % imbalance by count and the loads read at
  // every check. Bisection recuts the column across its height at first and across the
  // tank's length later, so a rank comes to own the particles at the step. When the
  // recut came after a step rather than before the next, that rank read wall particles
  // extrapolated from its old set: 0.29 of the peak load off on 2 ranks, 0.30 on 4.
  using V = Space2d::Vector;
  for (const mpi::Cuts cuts : both_cuts) {
    CAPTURE(name(cuts));
    const double dx = 0.01, g = 9.81;
    const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(g, 0.4), .gamma = 7};
    sph::FluidParams<Space2d> params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g),
                                     .tank = {.box = Box<Space2d>{V(0, 0), V(0.8, 0.6)}}};
    params.tank.walls[3] = false;  // open at the top
    params.solids = {rectangle(Box<Space2d>{V(0.25, 0), V(0.35, 0.05)})};
    const auto models = models_of<Fluid2>(eos);
    const sph::Particles<Space2d> water = sph::water_block(Box<Space2d>{V(0, 0), V(0.2, 0.4)}, dx, eos, g);
    const bool root = world_rank() == 0;
    mpi::Decomposition dec = by_count(cuts);
    dec.rebalance_every = 25;
    dec.rebalance_above = 0.05;
    mpi::DistributedFluid<Fluid2> dist(MPI_COMM_WORLD, root ? water : sph::Particles<Space2d>(0), params, models, dec);
    std::optional<Fluid2> ref;
    if (root) ref.emplace(water, params, models.eos, models.viscosity, models.xsph);
    double dev = 0, peak = 0;
    const double dt = 4e-5;
    for (int k = 1; k <= 5500; ++k) {
      dist.step(dt);
      if (root) ref->step(dt);
      if (k % 25 != 0) continue;
      const auto loads = dist.solid_loads();
      if (!root) continue;
      const auto want = ref->solid_loads();
      peak = std::max({peak, want[0].force.norm(), std::abs(want[0].moment)});
      dev = std::max({dev, (loads[0].force - want[0].force).norm(), std::abs(loads[0].moment - want[0].moment)});
    }
    if (root) {
      std::printf("loads after recuts, %s, %d rank(s), 5500 steps, %d recuts: deviation %.3g of the peak %.3g N/m\n",
                  name(cuts), world_size(), dist.stats().rebalances, dev / peak, peak);
      CHECK(peak > 50.0);  // the surge is on the step
      if (world_size() == 1) CHECK(dev == 0.0);
      else CHECK(dev <= 1e-9 * peak);
    }
  }
}

TEST_CASE("A run resumed from per-rank checkpoints equals the uninterrupted run bit for bit") {
 for (const mpi::Cuts cuts : both_cuts) {
  CAPTURE(name(cuts));
  namespace fs = std::filesystem;
  Scene<Space2d> scene;
  const auto models = models_of<Fluid2>(scene.eos);
  const sph::Particles<Space2d> share = world_rank() == 0 ? scene.water : sph::Particles<Space2d>(0);
  mpi::Decomposition dec = by_count(cuts);
  dec.rebalance_every = 25;
  dec.rebalance_above = 0.05;
  const fs::path dir = fs::temp_directory_path() / ("sphfem_mpi_checkpoint_np" + std::to_string(world_size()));
  if (world_rank() == 0) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  const std::uint64_t hash = 0x5eed;
  mpi::DistributedFluid<Fluid2> a(MPI_COMM_WORLD, share, scene.params, models, dec);
  for (int k = 0; k < 200; ++k) a.step(a.stable_dt());
  mpi::write_checkpoints(dir / "run", a, hash);
  for (int k = 0; k < 300; ++k) a.step(a.stable_dt());
  const sph::Particles<Space2d> whole = a.gather(0);
  mpi::DistributedFluid<Fluid2> b(MPI_COMM_WORLD, share, scene.params, models, dec);
  mpi::read_checkpoints(dir / "run", b, hash);
  CHECK(b.step_count() == 200);
  for (int k = 0; k < 300; ++k) b.step(b.stable_dt());
  const sph::Particles<Space2d> resumed = b.gather(0);
  CHECK(b.time() == a.time());
  if (world_rank() == 0) {
    REQUIRE(resumed.size() == whole.size());
    const bool same = same_bits(resumed, whole);
    CHECK(same);
    std::printf("checkpoint, %s, %d rank(s): resumed at step 200, equal bit for bit at step 500: %s\n", name(cuts),
                world_size(), same ? "yes" : "no");
  }
  // Another scene's checkpoint, and (on several ranks) another rank's, are refused on every rank.
  mpi::DistributedFluid<Fluid2> c(MPI_COMM_WORLD, share, scene.params, models, dec);
  CHECK_THROWS_WITH_AS(mpi::read_checkpoints(dir / "run", c, hash + 1), doctest::Contains("checkpoint"),
                       io::CheckpointError);
  // Nor is one cut the other way.
  mpi::Decomposition other = dec;
  other.cuts = cuts == mpi::Cuts::slabs ? mpi::Cuts::bisection : mpi::Cuts::slabs;
  mpi::DistributedFluid<Fluid2> o(MPI_COMM_WORLD, share, scene.params, models, other);
  const std::string why = std::string("it was cut by ") + name(cuts) + ", read into a fluid cut by " + name(other.cuts);
  CHECK_THROWS_WITH_AS(mpi::read_checkpoints(dir / "run", o, hash), doctest::Contains(why.c_str()), io::CheckpointError);
  if (world_size() > 1) {
    fs::copy_file(mpi::checkpoint_file(dir / "run", world_rank()),
                  mpi::checkpoint_file(dir / "shifted", (world_rank() + 1) % world_size()));
    MPI_Barrier(MPI_COMM_WORLD);
    CHECK_THROWS_WITH_AS(mpi::read_checkpoints(dir / "shifted", c, hash),
                         doctest::Contains("resume on the rank count that wrote it"), io::CheckpointError);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  if (world_rank() == 0) fs::remove_all(dir);
 }
}

TEST_CASE("Bad decompositions and runaway steps stop every rank with a clear error") {
  Scene<Space2d> scene;
  const auto models = models_of<Fluid2>(scene.eos);
  const sph::Particles<Space2d> share = world_rank() == 0 ? scene.water : sph::Particles<Space2d>(0);
  mpi::Decomposition bad;
  bad.margin = 0.1;
  CHECK_THROWS_WITH_AS(mpi::DistributedFluid<Fluid2>(MPI_COMM_WORLD, share, scene.params, models, bad),
                       doctest::Contains("mpi::Decomposition: margin must be finite and >= 0.25"), std::invalid_argument);
  sph::FluidParams<Space2d> periodic = scene.params;
  periodic.tank.walls[0] = periodic.tank.walls[1] = false;
  periodic.tank.periodic[0] = true;
  mpi::Decomposition along_x;
  along_x.axis = 0;
  CHECK_THROWS_WITH_AS(mpi::DistributedFluid<Fluid2>(MPI_COMM_WORLD, share, periodic, models, along_x),
                       doctest::Contains("decomposition.axis must not be a periodic axis"), std::invalid_argument);
  mpi::Decomposition bisect_along_x = along_x;
  bisect_along_x.cuts = mpi::Cuts::bisection;
  CHECK_THROWS_WITH_AS(mpi::DistributedFluid<Fluid2>(MPI_COMM_WORLD, share, scene.params, models, bisect_along_x),
                       doctest::Contains("mpi::Decomposition: axis must be -1 with Cuts::bisection"), std::invalid_argument);
  if (world_size() > 1) {
    mpi::DistributedFluid<Fluid2> dist(MPI_COMM_WORLD, share, scene.params, models);
    CHECK_THROWS_WITH_AS(dist.step(0.2), doctest::Contains("more than half the halo margin"), std::runtime_error);
  }
}
