// The parts of a fluid step, one at a time:
// - every kernel's value and gradient (cubic spline, Wendland C2, quintic; 2-D and
//   3-D), at random separations inside the support; items = kernel evaluations;
// - the cell-list build and a full neighbour query (every particle's neighbours
//   inside 2h, through the 3^D candidate cells) for 10^3 ... 10^6 particles of a
//   2-D water block; items = particles;
// - the mirror ghosts of the same blocks standing in a tank corner (a wall on the
//   left and one below); items = particles, counter = ghosts;
// - the fused pair passes of the 20 000-particle dam break (`Fluid::evaluate_rates`:
//   ghosts, cell lists, packing, the density pass and the force pass) on 1 and 2
//   threads; items = particles.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include <sphfem/sph.hpp>

using namespace sphfem;

namespace {

template <class K>
void BM_kernel(benchmark::State& state) {
  using S = typename K::Space;
  using V = typename S::Vector;
  const K kernel{};
  const double h = 0.0133;
  const auto bound = kernel.bind(h);
  std::vector<V> x(4096);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto& xi : x) {  // uniform in the ball of the support radius
    do xi = V::NullaryExpr([&] { return u(rng); });
    while (xi.squaredNorm() > 1 || xi.squaredNorm() == 0);
    xi *= K::support * h;
  }
  for (auto _ : state) {
    double s = 0;
    V g = V::Zero();
    for (const V& xi : x) {
      const double r = xi.norm();
      s += bound.value(r);
      g += (bound.derivative(r) / r) * xi;  // ∇W
    }
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(g.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(x.size()));
}

// A square 2-D water block of about n particles (dx = 0.01) in the lower-left
// corner of a 4 m × 4 m tank.
sph::Particles<Space2d> block(Index n) {
  const double dx = 0.01, side = std::sqrt(static_cast<double>(n)) * dx;
  return sph::water_block(Box<Space2d>{Space2d::Vector(0, 0), Space2d::Vector(side, side)}, dx,
                          sph::Tait{.rho0 = 1000, .c0 = 60}, 9.81);
}
constexpr double kH = 1.33 * 0.01;

void BM_cell_list_build(benchmark::State& state) {
  const auto p = block(state.range(0));
  const double side = p.x().row(0).maxCoeff() + 0.01;
  sph::CellList<Space2d> cl(Box<Space2d>{Space2d::Vector(-0.03, -0.03), Space2d::Vector(side + 0.03, side + 0.03)}, 2 * kH);
  for (auto _ : state) {
    cl.build(p.x());
    benchmark::DoNotOptimize(cl.order().data());
  }
  state.SetItemsProcessed(state.iterations() * p.size());
  state.counters["particles"] = static_cast<double>(p.size());
}

void BM_neighbour_query(benchmark::State& state) {
  const auto p = block(state.range(0));
  const double side = p.x().row(0).maxCoeff() + 0.01;
  sph::CellList<Space2d> cl(Box<Space2d>{Space2d::Vector(-0.03, -0.03), Space2d::Vector(side + 0.03, side + 0.03)}, 2 * kH);
  cl.build(p.x());
  const auto x = p.x();
  const double r2max = 4 * kH * kH;
  long pairs = 0;
  for (auto _ : state) {
    pairs = 0;
    for (Index i = 0; i < p.size(); ++i)
      cl.for_each_candidate(x.col(i), [&](Index j) { pairs += (x.col(i) - x.col(j)).squaredNorm() < r2max && j != i; });
    benchmark::DoNotOptimize(pairs);
  }
  state.SetItemsProcessed(state.iterations() * p.size());
  state.counters["neighbours_per_particle"] = static_cast<double>(pairs) / static_cast<double>(p.size());
}

void BM_mirror_ghosts(benchmark::State& state) {
  const auto p = block(state.range(0));
  sph::Tank<Space2d> tank{.box = Box<Space2d>{Space2d::Vector(0, 0), Space2d::Vector(40, 40)}};
  sph::MirrorGhosts<Space2d> ghosts;
  for (auto _ : state) {
    ghosts.generate(tank, p, 2 * kH);
    benchmark::DoNotOptimize(ghosts.size());
  }
  state.SetItemsProcessed(state.iterations() * p.size());
  state.counters["ghosts"] = static_cast<double>(ghosts.size());
}

void BM_pair_passes(benchmark::State& state) {
  using S = Space2d;
  using V = S::Vector;
  set_num_threads(static_cast<int>(state.range(0)));
  const double dx = 0.01, g = 9.81;
  const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(g, 2.0), .gamma = 7};
  sph::FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g), .tank = {.box = Box<S>{V(0, 0), V(4, 3)}}};
  sph::Fluid<S> fluid(sph::water_block(Box<S>{V(0, 0), V(1, 2)}, dx, eos, g), params, eos, sph::Monaghan{}, sph::XSPH{});
  for (int i = 0; i < 250; ++i) fluid.step(2e-5);  // flowing, as in dam_break_step
  for (auto _ : state) fluid.evaluate_rates();
  state.SetItemsProcessed(state.iterations() * fluid.particles().size());
  state.counters["threads"] = static_cast<double>(num_threads());
}

}  // namespace

BENCHMARK(BM_kernel<sph::CubicSpline<Space2d>>)->Name("kernel/cubic_spline/2d");
BENCHMARK(BM_kernel<sph::WendlandC2<Space2d>>)->Name("kernel/wendland_c2/2d");
BENCHMARK(BM_kernel<sph::QuinticSpline<Space2d>>)->Name("kernel/quintic/2d");
BENCHMARK(BM_kernel<sph::CubicSpline<Space3d>>)->Name("kernel/cubic_spline/3d");
BENCHMARK(BM_kernel<sph::WendlandC2<Space3d>>)->Name("kernel/wendland_c2/3d");
BENCHMARK(BM_kernel<sph::QuinticSpline<Space3d>>)->Name("kernel/quintic/3d");
BENCHMARK(BM_cell_list_build)->Name("cell_list/build")->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_neighbour_query)->Name("cell_list/neighbour_query")->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_mirror_ghosts)->Name("mirror_ghosts/generate")->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_pair_passes)->Name("pair_passes/dam_break_20k")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
