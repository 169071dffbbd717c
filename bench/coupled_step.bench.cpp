// The paper's problem size: 20 000 particles and a 4 × 30 = 120-element plate
// (10 mm × 0.1 m, E = 5 MPa, zeta = 0.12, Wilson-θ, Q4Eas), Δt = 2e-5 s. The water
// column 0.25 m × 0.5 m (dx = 2.5 mm) leans on the plate from the start, so every
// coupled step has contacts (about one particle layer along the 0.1 m face, then
// the overflow). Fluid-only: the same fluid stepped without the plate. The ratio
// of the two times is the coupled throughput relative to fluid-only (target ≥ 0.8).
//
// `--paired R` (before the Google Benchmark flags) first runs a paired comparison
// on 1 and 2 threads (bench/paired.hpp): the coupled system and the fluid-only
// fluid take turns in bursts of 20 steps, R rounds, wall-clock time; each round
// gives one throughput ratio (fluid-only time / coupled time), printed as median
// and quartiles. That is the figure docs/performance.md quotes.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>
#include <string>

#include <sphfem/contact.hpp>
#include <sphfem/fem.hpp>
#include <sphfem/scenes/paper.hpp>
#include <sphfem/sph.hpp>

#include "paired.hpp"

namespace {
using S = sphfem::Space2d;
using V = S::Vector;
using sphfem::Index;
namespace sph = sphfem::sph;
namespace fem = sphfem::fem;
namespace ct = sphfem::contact;
using Fluid = sph::Fluid<S>;
using Plate = fem::Solver<S, fem::Q4Eas<S>, fem::WilsonTheta, fem::RayleighModal>;

constexpr double kDx = 0.0025, kDt = sphfem::scenes::paper_dt, kG = 9.81, kW = 0.25, kH = 0.5;

std::unique_ptr<Fluid> make_fluid() {
  const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(kG, kH), .gamma = 7};
  sph::FluidParams<S> fp{.h = 1.33 * kDx, .dx = kDx, .gravity = V(0, -kG),
                         .tank = {.box = sphfem::Box<S>{V(0, 0), V(1.0, 0.7)}}};
  return std::make_unique<Fluid>(sph::water_block(sphfem::Box<S>{V(0, 0), V(kW, kH)}, kDx, eos, kG), fp, eos,
                                 sph::Monaghan{.alpha = 1, .beta = 0.2}, sph::XSPH{.eps = 0.05});
}

// The paper's plate against the column's right face.
std::unique_ptr<Plate> make_plate() {
  sphfem::scenes::Plate spec = sphfem::scenes::paper_plate();
  spec.shape.x0 = kW;
  const fem::Rectangle<S> r = sphfem::scenes::plate_rectangle<S>(spec);
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::bottom));
  fem::Structure<S, fem::Q4Eas<S>> st(fem::make_rectangle(r), sphfem::scenes::plate_material<S>(spec), c);
  return std::make_unique<Plate>(std::move(st), fem::WilsonTheta{}, sphfem::scenes::plate_damping(spec));
}

constexpr int kWarmup = 20;

// The paper's coupling with a stopwatch on its exchange (the structure's solves,
// the predictions, the searches and the contact solves; not the structure's
// begin_step, commit or the after-step penetration check).
struct TimedContact : ct::ContactMechanics<S> {
  TimedContact() : ct::ContactMechanics<S>(ct::ContactParams{}) {}
  double exchange_ms = 0;
  template <class F, class St>
  ct::ExchangeRecord<S> exchange(F& f, St& st, double dt, const Eigen::VectorXd& load) {
    const double t0 = sphfem_bench::wall_ms();
    auto r = ct::ContactMechanics<S>::exchange(f, st, dt, load);
    exchange_ms += sphfem_bench::wall_ms() - t0;
    return r;
  }
};
using System = ct::CoupledSystem<Fluid, Plate, TimedContact>;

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
  System sys(*fluid, *plate);
  for (int k = 0; k < kWarmup; ++k) (void)sys.step(kDt);
  sys.coupling().exchange_ms = 0;
  double contacts = 0, passes = 0, newton = 0;
  for (auto _ : state) {
    const auto r = sys.step(kDt);
    newton += plate->last_iterations();
    contacts += double(r.contacts);
    passes += r.passes;
  }
  state.SetItemsProcessed(state.iterations() * fluid->particles().size());
  state.counters["contacts"] = contacts / double(state.iterations());
  state.counters["passes"] = passes / double(state.iterations());
  state.counters["newton_last_solve"] = newton / double(state.iterations());  // iterations of the step's last structure solve
  state.counters["exchange_ms"] = sys.coupling().exchange_ms / double(state.iterations());
}

std::string g_paired_filter;  // unused: one pair per thread count

void run_paired(int rounds) {
  const int before = sphfem::num_threads();
  for (const int threads : {1, 2}) {
    sphfem::set_num_threads(threads);
    auto fluid_only = make_fluid();
    auto fluid = make_fluid();
    auto plate = make_plate();
    System sys(*fluid, *plate);
    for (int k = 0; k < kWarmup; ++k) fluid_only->step(kDt), (void)sys.step(kDt);
    sys.coupling().exchange_ms = 0;
    long long coupled_steps = 0;
    const auto r = sphfem_bench::paired_ratio(
        rounds, 20, [&] { (void)sys.step(kDt), ++coupled_steps; }, [&] { fluid_only->step(kDt); }, sphfem_bench::wall_ms);
    // a/b is coupled time over fluid time; throughput is the inverse (quartiles swap).
    std::printf("paired coupled vs fluid-only/%d thread(s): coupled %.4f ms  fluid-only %.4f ms  throughput ratio median "
                "%.4f  (quartiles %.4f %.4f, %d rounds); exchange %.4f ms per step\n",
                threads, r.a_ms, r.b_ms, 1 / r.ratio, 1 / r.q3, 1 / r.q1, rounds,
                sys.coupling().exchange_ms / double(coupled_steps));
  }
  sphfem::set_num_threads(before);
}
}  // namespace

BENCHMARK(BM_fluid_only)->Unit(benchmark::kMillisecond)->Iterations(60)->Repetitions(3);
BENCHMARK(BM_coupled)->Unit(benchmark::kMillisecond)->Iterations(60)->Repetitions(3);
int main(int argc, char** argv) {
  const int rounds = sphfem_bench::take_paired_flags(argc, argv, g_paired_filter, "coupled_step");
  if (rounds < 0) return 2;
  benchmark::Initialize(&argc, argv);
  if (rounds > 0) run_paired(rounds);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
