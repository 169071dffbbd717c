// The paper's problem size in 2-D: 20 000 particles and a 4 × 30 = 120-element plate
// (10 mm × 0.1 m, E = 5 MPa, zeta = 0.12, Wilson-θ, Q4Eas), Δt = 2e-5 s. The water
// column 0.25 m × 0.5 m (dx = 2.5 mm) leans on the plate from the start, so every
// coupled step has contacts (about one particle layer along the 0.1 m face, then
// the overflow). Fluid-only: the same fluid stepped without the plate. The ratio
// of the two times is the coupled throughput relative to fluid-only (target ≥ 0.8).
//
// The same in 3-D (`_3d`): the column 0.25 × 0.1 × 0.5 m at dx = 5 mm (100 000
// particles) in a tank 0.1 m deep, leaning on the plate made 50 mm wide (centred in
// the depth, free at its sides: the water also flows round it), 4 × 2 × 30 = 240
// Hex8Eas, clamped at its base; target ≥ 0.75 (issue 20).
//
// `--paired R` (before the Google Benchmark flags) first runs a paired comparison
// on 1 and 2 threads (bench/paired.hpp), in 2-D and 3-D: the coupled system and the
// fluid-only fluid take turns in bursts of 20 steps, R rounds, wall-clock time; each
// round gives one throughput ratio (fluid-only time / coupled time), printed as
// median and quartiles. That is the figure docs/performance.md quotes.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>
#include <string>
#include <type_traits>

#include <sphfem/contact.hpp>
#include <sphfem/fem.hpp>
#include <sphfem/fem/elements/hex8.hpp>
#include <sphfem/scenes/paper.hpp>
#include <sphfem/sph.hpp>

#include "paired.hpp"

namespace {
using sphfem::Index;
namespace sph = sphfem::sph;
namespace fem = sphfem::fem;
namespace ct = sphfem::contact;

/// The case in dimension `S::dim` (see the file comment).
template <class S>
struct Case {
  using V = typename S::Vector;
  using Fluid = sph::Fluid<S>;
  using Element = std::conditional_t<S::dim == 3, fem::Hex8Eas<S>, fem::Q4Eas<S>>;
  using Plate = fem::Solver<S, Element, fem::WilsonTheta, fem::RayleighModal>;
  static constexpr bool three = S::dim == 3;
  static constexpr double dx = three ? 0.005 : 0.0025, dt = sphfem::scenes::paper_dt, g = 9.81, w = 0.25, h = 0.5,
                          depth = 0.1, plate_width = 0.05;
  static constexpr const char* name = three ? "3-D" : "2-D";
  /// (x, height) in 2-D, (x, depth, height) in 3-D.
  static V at(double x, double y, double z) {
    if constexpr (three) return V(x, y, z);
    else return V(x, z);
  }

  static std::unique_ptr<Fluid> make_fluid() {
    const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(g, h), .gamma = 7};
    sph::FluidParams<S> fp{.h = 1.33 * dx, .dx = dx, .gravity = at(0, 0, -g),
                           .tank = {.box = sphfem::Box<S>{at(0, 0, 0), at(1.0, depth, 0.7)}}};
    return std::make_unique<Fluid>(sph::water_block(sphfem::Box<S>{at(0, 0, 0), at(w, depth, h)}, dx, eos, g), fp, eos,
                                   sph::Monaghan{.alpha = 1, .beta = 0.2}, sph::XSPH{.eps = 0.05});
  }

  /// The paper's plate against the column's face (in 3-D a block across part of the depth).
  static std::unique_ptr<Plate> make_plate() {
    sphfem::scenes::Plate spec = sphfem::scenes::paper_plate();
    spec.shape.x0 = w;
    fem::Constraints<S> c;
    const auto mesh = [&] {
      if constexpr (three) {
        const fem::Block<S> blk{.origin = V(w, 0.5 * (depth - plate_width), 0),
                                .size = V(spec.shape.width, plate_width, spec.shape.height),
                                .nx = spec.nx, .ny = 2, .nz = spec.ny};
        c.clamp(blk.face_nodes(fem::Face::z_lo));
        return fem::make_block(blk);
      } else {
        const fem::Rectangle<S> r = sphfem::scenes::plate_rectangle<S>(spec);
        c.clamp(r.edge_nodes(fem::Edge::bottom));
        return fem::make_rectangle(r);
      }
    }();
    fem::Structure<S, Element> st(mesh, sphfem::scenes::plate_material<S>(spec), c);
    return std::make_unique<Plate>(std::move(st), fem::WilsonTheta{}, sphfem::scenes::plate_damping(spec));
  }

  // The paper's coupling with a stopwatch on its exchange (the structure's solves,
  // the predictions, the searches and the contact solves; not the structure's
  // begin_step, commit or the after-step penetration check).
  struct TimedContact : ct::ContactMechanics<S> {
    TimedContact() : ct::ContactMechanics<S>(ct::ContactParams{}) {}
    double exchange_ms = 0;
    template <class F, class St>
    ct::ExchangeRecord<S> exchange(F& f, St& st, double step, const Eigen::VectorXd& load) {
      const double t0 = sphfem_bench::wall_ms();
      auto r = ct::ContactMechanics<S>::exchange(f, st, step, load);
      exchange_ms += sphfem_bench::wall_ms() - t0;
      return r;
    }
  };
  using System = ct::CoupledSystem<Fluid, Plate, TimedContact>;
};

constexpr int kWarmup = 20;

template <class S>
void BM_fluid_only(benchmark::State& state) {
  using C = Case<S>;
  auto fluid = C::make_fluid();
  for (int k = 0; k < kWarmup; ++k) fluid->step(C::dt);
  for (auto _ : state) fluid->step(C::dt);
  state.SetItemsProcessed(state.iterations() * fluid->particles().size());
  state.counters["particles"] = double(fluid->particles().size());
}

template <class S>
void BM_coupled(benchmark::State& state) {
  using C = Case<S>;
  auto fluid = C::make_fluid();
  auto plate = C::make_plate();
  typename C::System sys(*fluid, *plate);
  for (int k = 0; k < kWarmup; ++k) (void)sys.step(C::dt);
  sys.coupling().exchange_ms = 0;
  double contacts = 0, passes = 0, newton = 0;
  long long inside = 0;
  for (auto _ : state) {
    const auto r = sys.step(C::dt);
    newton += plate->last_iterations();
    contacts += double(r.contacts);
    passes += r.passes;
    inside += r.particles_inside;
  }
  state.SetItemsProcessed(state.iterations() * fluid->particles().size());
  state.counters["contacts"] = contacts / double(state.iterations());
  state.counters["passes"] = passes / double(state.iterations());
  state.counters["newton_last_solve"] = newton / double(state.iterations());  // iterations of the step's last structure solve
  state.counters["exchange_ms"] = sys.coupling().exchange_ms / double(state.iterations());
  state.counters["elements"] = double(plate->structure().mesh().num_elements());
  if (inside > 0) state.SkipWithError("particles ended a step inside the plate");
}

std::string g_paired_filter;  // unused: one pair per thread count and dimension

template <class S>
void run_paired(int rounds) {
  using C = Case<S>;
  const int before = sphfem::num_threads();
  for (const int threads : {1, 2}) {
    sphfem::set_num_threads(threads);
    auto fluid_only = C::make_fluid();
    auto fluid = C::make_fluid();
    auto plate = C::make_plate();
    typename C::System sys(*fluid, *plate);
      for (int k = 0; k < kWarmup; ++k) fluid_only->step(C::dt), (void)sys.step(C::dt);
    sys.coupling().exchange_ms = 0;
    long long coupled_steps = 0, inside = 0;
    const auto r = sphfem_bench::paired_ratio(
        rounds, 20, [&] { inside += sys.step(C::dt).particles_inside, ++coupled_steps; }, [&] { fluid_only->step(C::dt); },
        sphfem_bench::wall_ms);
    // a/b is coupled time over fluid time; throughput is the inverse (quartiles swap).
    std::printf("paired coupled vs fluid-only, %s, %lld particles, %lld elements/%d thread(s): coupled %.4f ms  "
                "fluid-only %.4f ms  throughput ratio median %.4f  (quartiles %.4f %.4f, %d rounds); exchange %.4f ms "
                "per step; particle-steps inside the plate %lld\n",
                C::name, static_cast<long long>(fluid->particles().size()),
                static_cast<long long>(plate->structure().mesh().num_elements()), threads, r.a_ms, r.b_ms, 1 / r.ratio,
                1 / r.q3, 1 / r.q1, rounds, sys.coupling().exchange_ms / double(coupled_steps), inside);
  }
  sphfem::set_num_threads(before);
}
}  // namespace

BENCHMARK(BM_fluid_only<sphfem::Space2d>)->Name("BM_fluid_only")->Unit(benchmark::kMillisecond)->Iterations(60)->Repetitions(3);
BENCHMARK(BM_coupled<sphfem::Space2d>)->Name("BM_coupled")->Unit(benchmark::kMillisecond)->Iterations(60)->Repetitions(3);
BENCHMARK(BM_fluid_only<sphfem::Space3d>)->Name("BM_fluid_only_3d")->Unit(benchmark::kMillisecond)->Iterations(20)->Repetitions(3);
BENCHMARK(BM_coupled<sphfem::Space3d>)->Name("BM_coupled_3d")->Unit(benchmark::kMillisecond)->Iterations(20)->Repetitions(3);
int main(int argc, char** argv) {
  const int rounds = sphfem_bench::take_paired_flags(argc, argv, g_paired_filter, "coupled_step");
  if (rounds < 0) return 2;
  benchmark::Initialize(&argc, argv);
  if (rounds > 0) {
    run_paired<sphfem::Space2d>(rounds);
    run_paired<sphfem::Space3d>(rounds);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
