// Example 04: the paper's coupled problem, written out as a program. A water column
// collapses onto the 10 mm rubber plate clamped at the middle of the tank's floor;
// the SPH fluid and the FEM plate meet through contact mechanics. Each section
// below is one step of setting up such a run with the library; the README beside
// this file says what to look at in the output.
//
// Usage: 04_dam_break_on_plate [--quick] [--out DIR] [--dx M] [--end-time S] [--threads N]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include <sphfem/contact.hpp>
#include <sphfem/contact/stability.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/fem.hpp>
#include <sphfem/fem/stability.hpp>
#include <sphfem/io/csv.hpp>
#include <sphfem/scenes/paper.hpp>
#include <sphfem/sph.hpp>

#include "../common/cli.hpp"

using namespace sphfem;
using S = Space2d;  // 2-D, double precision: everything is per metre of depth
using V = S::Vector;

int main(int argc, char** argv) try {
  // --- 1. Options. CLI11 gives --help, typed values, ranges and clear errors. ---
  CLI::App app{"The paper's dam break on a 10 mm rubber plate (SPH + FEM + contact)."};
  bool quick = false;
  std::filesystem::path out = "out/04_dam_break_on_plate";
  double dx = 0.002, end_time = 1.0;
  int threads = 0;
  app.option_defaults()->always_capture_default();
  app.add_flag("--quick", quick, "dx = 10 mm to 0.32 s (the peak deflection), and check the result");
  app.add_option("--out", out, "output folder");
  app.add_option("--dx", dx, "particle spacing, m (the paper: 0.002)")->check(examples::in_range(0.001, 0.02));
  app.add_option("--end-time", end_time, "simulated time, s")->check(examples::in_range(1e-3, 10.0));
  app.add_option("--threads", threads, "OpenMP threads (0: OpenMP's default)")->check(CLI::Range(0, 4096));
  CLI11_PARSE(app, argc, argv);
  if (quick) {
    if (app.count("--dx") == 0) dx = 0.01;
    if (app.count("--end-time") == 0) end_time = 0.32;
  }
  if (threads > 0) set_num_threads(threads);

  // --- 2. The fluid. A 0.2 m x 0.4 m column at rest in hydrostatic balance, in a
  // 0.8 m x 0.6 m tank with mirror walls left, right and below. The Tait sound
  // speed is ten times the largest free-fall speed (Mach <= 0.1, the paper's rule).
  const double g = 9.81, H = 0.4;
  const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(g, H), .gamma = 7};
  const sph::FluidParams<S> fp{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g),
                               .tank = {.box = Box<S>{V(0, 0), V(0.8, 0.6)}}};
  // Cubic spline, Monaghan viscosity (alpha = 1, beta = 0.2), XSPH 0.05, leap-frog:
  // the paper's fluid, every policy a template argument of sph::Fluid.
  sph::Fluid<S> fluid(sph::water_block(Box<S>{V(0, 0), V(0.2, H)}, dx, eos, g), fp, eos,
                      sph::Monaghan{.alpha = 1.0, .beta = 0.2}, sph::XSPH{.eps = 0.05});

  // --- 3. The plate. 10 mm x 100 mm at x = 0.4 m, 4 x 30 Q4-EAS elements (enhanced
  // strains: no locking in bending), St Venant-Kirchhoff rubber in plane strain,
  // clamped along its base. Rayleigh damping of 12 % on the first two dry modes;
  // Wilson-theta 1.42, the paper's integrator, unconditionally stable.
  // The numbers are the library's one definition of the paper's plate (scenes/paper.hpp).
  const scenes::Plate spec = scenes::paper_plate();
  const fem::Rectangle<S> r = scenes::plate_rectangle<S>(spec);
  fem::Constraints<S> clamp;
  clamp.clamp(r.edge_nodes(fem::Edge::bottom));
  fem::Structure<S, fem::Q4Eas<S>> rubber(fem::make_rectangle(r), scenes::plate_material<S>(spec), clamp);
  using Plate = fem::Solver<S, fem::Q4Eas<S>, fem::WilsonTheta, fem::RayleighModal>;
  Plate plate(std::move(rubber), fem::WilsonTheta{.theta = 1.42}, scenes::plate_damping(spec));
  const Index tip = plate.nearest_node(V(0.4, 0.1));  // middle of the free edge

  // --- 4. The coupling. Contact mechanics: each step a Schur-complement solve for
  // the contact forces that keep the particles out of the plate, with the plate's
  // compliance; the force acts on the particles as an impulse before the drift and
  // on the plate at the end of the step (docs/coupling.md). The plate also
  // carries its own weight. The monitor stops the run if fluid + plate energy grows.
  contact::CoupledSystem<sph::Fluid<S>, Plate> sys(fluid, plate, contact::ContactMechanics<S>{});
  sys.set_structure_load(plate.structure().body_force(V(0, -g)));
  contact::CoupledMonitor<decltype(sys)> monitor(sys, {.energy_tolerance = 0.05, .every = 10});
  contact::CrossingDetector<S> crossing;  // follows every particle by id through the plate's outline
  (void)crossing.observe(fluid, plate);

  // --- 5. The run. The paper's fixed step, 2e-5 s, checked against the fluid's
  // CFL and force limits and the plate's (Wilson-theta has none) before it starts.
  const double dt = scenes::paper_dt;
  (void)sph::check_fixed_dt(fluid, dt);
  (void)fem::check_fixed_dt(plate, dt);
  io::CsvSeries tip_csv({"t_s", "ux_m", "uy_m"});
  io::CsvSeries energy({"t_s", "kinetic_J", "strain_J", "rayleigh_J", "algorithmic_J", "transferred_J", "residual_J"});
  double peak_tip = 0, peak_tip_t = 0, peak_plate = 0, worst_residual = 0, worst_balance = 0;
  const long long every = std::max(1LL, std::llround(1e-3 / dt));  // 1 kHz samples
  while (fluid.time() < end_time - 0.5 * dt) {
    const auto rec = monitor.step(sys, dt);
    (void)crossing.observe(fluid, plate);
    const double f = rec.force_on_fluid.norm();
    worst_balance = std::max(worst_balance, (rec.force_on_fluid + rec.force_on_structure).norm() / std::max(f, 1.0));
    const V u = plate.node_displacement(tip);
    if (u.norm() > peak_tip) peak_tip = u.norm(), peak_tip_t = fluid.time();
    const fem::Energy e = plate.energy();
    peak_plate = std::max(peak_plate, e.kinetic + e.strain - e.initial);
    worst_residual = std::max(worst_residual, std::abs(e.residual()));
    if (fluid.step_count() % every == 0) {
      tip_csv.add_row({fluid.time(), u.x(), u.y()});
      energy.add_row({fluid.time(), e.kinetic, e.strain, e.dissipated, e.algorithmic, sys.transferred_energy(), e.residual()});
    }
  }

  // --- 6. The outputs: complete files or none (each is written whole, atomically).
  std::filesystem::create_directories(out);
  tip_csv.write(out / "tip.csv");
  energy.write(out / "energy.csv");
  const fem::Energy e = plate.energy();
  std::printf("04_dam_break_on_plate: dx = %g m (%td particles), %lld steps to t = %.3f s\n", dx, fluid.particles().size(),
              fluid.step_count(), fluid.time());
  std::printf("  peak tip displacement %.3f mm at t = %.4f s\n", 1e3 * peak_tip, peak_tip_t);
  std::printf("  energy transferred to the plate %.4f J/m; Rayleigh %.4f, Wilson-theta's own %.4f J/m; "
              "largest |balance residual| %.2e J/m of a peak %.4f J/m\n",
              sys.transferred_energy(), e.dissipated, e.algorithmic, worst_residual, peak_plate);
  std::printf("  action = reaction to %.1e; %lld crossings of the plate; energy growth %.2e of the releasable energy\n",
              worst_balance, crossing.total_crossings(), monitor.max_excess());
  std::printf("  wrote %s and %s\n", (out / "tip.csv").string().c_str(), (out / "energy.csv").string().c_str());

  // --- 7. What --quick checks (exit 1 otherwise): no particle through the plate,
  // action = reaction, the plate's energy balance closed, and the peak tip within
  // 15 % of the dx = 2 mm run (46.79 mm, docs/paper-reproduction.md; dx = 10 mm
  // gives 50.4 mm, docs/tradeoffs.md).
  if (quick) {
    const bool ok = crossing.total_crossings() == 0 && crossing.total_inside() == 0 && worst_balance < 1e-12 &&
                    worst_residual <= 0.01 * peak_plate && std::abs(peak_tip / 46.79e-3 - 1) <= 0.15;
    std::printf("04_dam_break_on_plate: --quick checks %s\n", ok ? "passed" : "FAILED");
    return ok ? 0 : 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 1;
}
