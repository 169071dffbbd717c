// The paper's problem size: 20 000 particles and a 4 × 30 = 120-element plate
// (10 mm × 0.1 m, E = 5 MPa, zeta = 0.12, Wilson-θ, Q4Eas), Δt = 2e-5 s. The water
// column 0.25 m × 0.5 m (dx = 2.5 mm) leans on the plate from the start, so every
// coupled step has contacts (about one particle layer along the 0.1 m face, then
// the overflow). Fluid-only: the same fluid stepped without the plate. The ratio
// of the two times is the coupled throughput relative to fluid-only (target ≥ 0.8).
#include <benchmark/benchmark.h>

#include <memory>

#include <sphfem/contact.hpp>
#include <sphfem/fem.hpp>
#include <sphfem/sph.hpp>

namespace {
using S = sphfem::Space2d;
using V = S::Vector;
using sphfem::Index;
namespace sph = sphfem::sph;
namespace fem = sphfem::fem;
namespace ct = sphfem::contact;
using Fluid = sph::Fluid<S>;
using Plate = fem::Solver<S, fem::Q4Eas<S>, fem::WilsonTheta, fem::RayleighModal>;

constexpr double kDx = 0.0025, kDt = 2e-5, kG = 9.81, kW = 0.25, kH = 0.5;

std::unique_ptr<Fluid> make_fluid() {
  const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(kG, kH), .gamma = 7};
  sph::FluidParams<S> fp{.h = 1.33 * kDx, .dx = kDx, .gravity = V(0, -kG),
                         .tank = {.box = sphfem::Box<S>{V(0, 0), V(1.0, 0.7)}}};
  return std::make_unique<Fluid>(sph::water_block(sphfem::Box<S>{V(0, 0), V(kW, kH)}, kDx, eos, kG), fp, eos,
                                 sph::Monaghan{.alpha = 1, .beta = 0.2}, sph::XSPH{.eps = 0.05});
}

std::unique_ptr<Plate> make_plate() {
  fem::Rectangle<S> r{.origin = V(kW, 0), .width = 0.01, .height = 0.1, .nx = 4, .ny = 30};
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::bottom));
  fem::Structure<S, fem::Q4Eas<S>> st(fem::make_rectangle(r), {.E = 5e6, .nu = 0.45, .rho = 1300}, c);
  return std::make_unique<Plate>(std::move(st), fem::WilsonTheta{}, fem::RayleighModal{.zeta = 0.12});
}

constexpr int kWarmup = 20;

void BM_fluid_only(benchmark::State& state) {
  auto fluid = make_fluid();
  for (int k = 0; k < kWarmup; ++k) fluid->step(kDt);
  for (auto _ : state) fluid->step(kDt);
  state.SetItemsProcessed(state.iterations() * fluid->particles().size());
  state.counters["particles"] = double(fluid->particles().size());
}

void BM_coupled(benchmark::State& state) {
  auto fluid = make_fluid();
  auto plate = make_plate();
  ct::CoupledSystem<Fluid, Plate> sys(*fluid, *plate);
  for (int k = 0; k < kWarmup; ++k) (void)sys.step(kDt);
  double contacts = 0, passes = 0;
  for (auto _ : state) {
    const auto r = sys.step(kDt);
    contacts += double(r.contacts);
    passes += r.passes;
  }
  state.SetItemsProcessed(state.iterations() * fluid->particles().size());
  state.counters["contacts"] = contacts / double(state.iterations());
  state.counters["passes"] = passes / double(state.iterations());
}

// The exchange alone (search, solves, structure) is what coupling adds: measured
// inside the fluid hook of a step whose fluid part is the same as fluid-only.
}  // namespace

BENCHMARK(BM_fluid_only)->Unit(benchmark::kMillisecond)->Iterations(60)->Repetitions(3);
BENCHMARK(BM_coupled)->Unit(benchmark::kMillisecond)->Iterations(60)->Repetitions(3);
BENCHMARK_MAIN();
