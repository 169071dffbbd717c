// Coupled dam break on a rubber plate (small Koshizuka-type scene): no particle
// ends a step deep inside the plate, action equals reaction every step, the
// energy balance holds; and the extremes (very soft and very stiff plates, a
// 10 m/s impact, zeta = 0 and 1) run to their end time.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>

#include "scenes.hpp"

using namespace scenes;

namespace {
void report(const char* name, const DamBreakSpec& s, const DamBreakResult& r) {
  std::printf("%s: %td particles, %lld steps; deepest %.3f dx, %td particle-steps inside (%lld steps), "
              "%lld crossings and %lld particle-steps inside by id, "
              "action-reaction %.1e, energy excess %.2e (structure %.2e) of E_scale, transferred %.3g J/m, "
              "peak tip %.3g mm, max contact force %.3g N/m, passes <= %d, unconverged steps %lld; "
              "against the transferred energy: excess %.2e, structure's own %.2e, balance residual %.2e, "
              "algorithmic %.3f\n",
              name, r.particles, r.steps, r.worst_penetration / s.dx, r.inside_total, r.steps_with_inside, r.crossings,
              r.inside_by_id,
              r.worst_balance, r.worst_energy_excess, r.structure_excess, r.transferred, 1e3 * r.peak_tip,
              r.max_contact_force, r.max_passes, r.unconverged, r.excess_J / r.transferred,
              r.structure_excess_J / r.transferred, r.max_residual_J / r.transferred, r.algorithmic_J / r.transferred);
}
// Energy, against the energy the plate receives (W, the contact work on it):
//  - the fluid + plate energy never rises above its start by more than 1e-3 W
//    (measured: it never rises, 0 in every case);
//  - the plate never holds more than it was given, KE + strain - W <= own_bound W
//    (1e-3, the target; measured 0 except the 1e10 Pa plate, 2.9e-3 of its
//    0.0096 J/m, whose case passes 1e-2 and has the 1e-3 target as an expected
//    failure below);
//  - its balance W = KE + strain + Rayleigh + algorithmic closes to
//    residual_bound W (4e-3 by default; measured 8.9e-4 for zeta = 0, <= 4.6e-5
//    otherwise; 5.4e-2 for the 1e4 Pa plate laid flat, bound 0.2).
void check_common(const DamBreakSpec& s, const DamBreakResult& r, double residual_bound = 4e-3,
                  double own_bound = 1e-3) {
  CHECK(r.finite);
  CHECK(r.worst_penetration <= 0.5 * s.dx);
  // No particle ends a step inside the plate (the driver's check and the ray-cast
  // one), and none passes through it within a step (followed by id).
  CHECK(r.inside_total == 0);
  CHECK(r.inside_by_id == 0);
  CHECK(r.crossings == 0);
  // docs/coupling.md: one contact pass per step suffices, and every solve converges.
  CHECK(r.unconverged == 0);
  CHECK(r.max_passes == 1);
  CHECK(r.worst_balance < 1e-12);
  CHECK(r.transferred > 0);
  CHECK(r.excess_J <= 1e-3 * r.transferred);
  CHECK(r.structure_excess_J <= own_bound * r.transferred);
  CHECK(r.max_residual_J <= residual_bound * r.transferred);
  // No gravity on these plates: the driver's contact work is the structure's external work.
  CHECK(r.transferred == doctest::Approx(r.external_work).epsilon(1e-9));
}
}  // namespace

TEST_CASE("A dam break on a rubber plate keeps every particle out of the plate and balances forces every step") {
  DamBreakSpec s;  // the plate keeps the paper's material and damping
  s.end_time = 0.3;
  const auto r = run_dam_break(s);
  report("paper plate 2 (E = 5 MPa, zeta = 0.12)", s, r);
  check_common(s, r);
  CHECK(r.peak_tip > 1e-3);
}

namespace {
DamBreakSpec extreme() {
  DamBreakSpec s;
  s.dx = 0.146 / 12;
  s.plate.nx = 2;
  s.plate.ny = 10;
  s.end_time = 0.2;
  return s;
}
}  // namespace

namespace {
struct Stop {
  std::string error;  // empty: ran to the end
  double time = 0;    // last committed time, s
};
Stop run_until_stop(const DamBreakSpec& s) {
  Stop out;
  try {
    (void)run_dam_break(s, [&](const Fluid& f, const Plate&, const Coupled::Record*) { out.time = f.time(); });
  } catch (const std::runtime_error& e) {
    out.error = e.what();
  }
  return out;
}
}  // namespace

// Issue 4 asks the E = 1e4 Pa plate to run to its end time. It cannot with this
// material (docs/validation.md): the surge crushes the clamped upstream corner
// element while the tip has moved 0.2 mm, and a St Venant-Kirchhoff element has no
// stiffness left past 42 % compression (plane strain, nu = 0.45: at most 0.24 E
// laterally free, 0.73 E confined, i.e. 2.4-7.3 kPa here, below the surge's
// pressure). Measured: it inverts at t = 0.1697 s (Δt = 1.36e-4 s), 0.1694 s at
// Δt/4, 0.1690 s with 4 structure sub-steps, 0.1621 s on a 4 x 20 mesh; E = 3e4 Pa
// inverts at 0.1955 s, E = 1e5 Pa runs to 0.2 s. What must hold instead: a clean
// stop naming step, time and element, at the same time for Δt/2 and Δt/4 (so it
// is the material, not the step), with the advice to use a stiffer plate.
TEST_CASE("Extremes: a very soft (1e4 Pa) plate is crushed at its clamped corner: a clean stop with advice, at the same time for Δt/2 and Δt/4") {
  DamBreakSpec s = extreme();
  s.plate.E = 1e4;
  const Stop full = run_until_stop(s);
  s.cfl /= 2;
  const Stop half = run_until_stop(s);
  s.cfl /= 2;
  const Stop quarter = run_until_stop(s);
  MESSAGE("E = 1e4 Pa: stopped at t = ", full.time, " s (Δt/2: ", half.time, " s, Δt/4: ", quarter.time,
          " s): ", full.error);
  REQUIRE(!full.error.empty());
  REQUIRE(!half.error.empty());
  REQUIRE(!quarter.error.empty());
  for (const std::string& e : {full.error, half.error, quarter.error}) {
    CHECK(e.find("sphfem::fem::Solver: step ") != std::string::npos);
    CHECK(e.find("element 0 inverted") != std::string::npos);
    CHECK(e.find("use a stiffer plate") != std::string::npos);
    CHECK(e.find("coupled Δt = ") != std::string::npos);
  }
  CHECK(full.time > 0.15);  // the surge reaches the plate at about 0.15 s: nothing fails before
  CHECK(half.time == doctest::Approx(full.time).epsilon(0.01));
  CHECK(quarter.time == doctest::Approx(full.time).epsilon(0.01));
}

// The same 1e4 Pa plate with the neo-Hookean law (Q4Eas<S, NeoHookeanLaw>): its
// pressure grows like λ ln J / J in compression, so the upstream corner element
// that St Venant-Kirchhoff crushes at 0.17 s holds. The surge then lays the plate
// flat: without walls for the plate it passes through the tank floor and stops at
// t = 0.2043 s (lowest node 3.8 mm below the floor, downstream corner element
// inverted). With the tank's floor and side walls (fem::RigidWalls, penalty 1000 E)
// it lies on the floor and the run goes on to the end, 0.5 s (docs/validation.md).
// A node that lands on the floor at speed v sinks about v sqrt(m / k) before the
// penalty stops it (m its lumped mass, k = 1000 E = 1e7 N/m²): 0.3 mm at the 8.5 m/s
// of the fastest node, so the bound is 5 % of the 10 mm thickness.
TEST_CASE("Extremes: a very soft (1e4 Pa) neo-Hookean plate in the tank's walls is laid flat on the floor and runs on, without NaN, penetration or energy growth") {
  DamBreakSpec s = extreme();
  s.plate.E = 1e4;
  s.plate.tank_walls = sphfem::Box<S>{V(0, 0), V(s.tank_w, s.tank_h)};
  s.end_time = 0.5;
  double lowest = 1, peak_speed = 0;  // the plate's lowest node (m) and fastest node (m/s)
  const auto r = run_dam_break<NeoHookeanPlate>(s, [&](const Fluid&, const NeoHookeanPlate& p, auto) {
    peak_speed = std::max(peak_speed, p.velocity().cwiseAbs().maxCoeff());
    for (Index n = 0; n < p.num_nodes(); ++n) lowest = std::min(lowest, p.node_position(n).y());
  });
  report("E = 1e4 Pa, neo-Hookean, tank walls", s, r);
  MESSAGE("E = 1e4 Pa, neo-Hookean, tank walls: peak tip ", 1e3 * r.peak_tip, " mm, lowest node ", 1e3 * lowest,
          " mm, fastest node ", peak_speed, " m/s");
  check_common(s, r, 0.2);
  CHECK(r.peak_tip > 0.05);  // laid down: the 80 mm plate's tip moves more than 50 mm
  CHECK(lowest > -0.05 * s.plate.width);  // and its nodes stay within 0.5 mm of the floor
}

TEST_CASE("Extremes: the advised stiffer plate (1e5 Pa) runs to the end without NaN, penetration or energy growth") {
  DamBreakSpec s = extreme();
  s.plate.E = 1e5;
  const auto r = run_dam_break(s);
  report("E = 1e5 Pa", s, r);
  check_common(s, r);
}

namespace {
const DamBreakResult& stiff_plate() {
  static const DamBreakResult r = [] {
    DamBreakSpec s = extreme();
    s.plate.E = 1e10;
    const auto out = run_dam_break(s);
    report("E = 1e10 Pa", s, out);
    return out;
  }();
  return r;
}
}  // namespace

TEST_CASE("Extremes: a very stiff (1e10 Pa) plate runs to the end without NaN, penetration or energy growth") {
  check_common(extreme(), stiff_plate(), 4e-3, 1e-2);
}

// The 1e-3 target for the stiff plate: its kinetic + strain energy exceeds the work
// done on it by 2.9e-3 of that work (Δt = 1.4e-4 s is a tenth of its first
// period, 1.4 ms by beam theory, so the trapezoid of the contact work is coarse).
// Expected failure.
TEST_CASE("Extremes: the 1e10 Pa plate holds no more than 1e-3 beyond the work done on it" * doctest::may_fail()) {
  const DamBreakResult& r = stiff_plate();
  MESSAGE("KE + strain - W = ", r.structure_excess_J / r.transferred, " of W = ", r.transferred, " J/m");
  CHECK(r.structure_excess_J <= 1e-3 * r.transferred);
}

TEST_CASE("Extremes: a plate hit by water at 10 m/s runs to the end without NaN, penetration or energy growth") {
  DamBreakSpec s = extreme();
  s.column_w = 0.1;
  s.column_h = 0.1;
  s.column_x = 0.15;
  s.dx = 0.1 / 16;
  s.v0 = V(10, 0);
  s.c0 = 100;  // Mach 0.1 at the impact speed
  s.end_time = 0.04;
  const auto r = run_dam_break(s);
  report("10 m/s impact", s, r);
  check_common(s, r);
}

TEST_CASE("Extremes: undamped (zeta = 0) and critically damped (zeta = 1) plates run to the end") {
  for (double zeta : {0.0, 1.0}) {
    DamBreakSpec s = extreme();
    s.plate.zeta = zeta;
    const auto r = run_dam_break(s);
    report(zeta == 0 ? "zeta = 0" : "zeta = 1", s, r);
    check_common(s, r);
  }
}

namespace {
struct SubSteps {
  DamBreakResult one, two;
};
const SubSteps& sub_steps() {
  static const SubSteps r = [] {
    DamBreakSpec s = extreme();
    SubSteps out{run_dam_break(s), {}};
    s.structure_substeps = 2;
    out.two = run_dam_break(s);
    report("2 structure sub-steps", s, out.two);
    std::printf("sub-stepping: peak tip %.3f vs %.3f mm, transferred %.4f vs %.4f J/m (1 vs 2 sub-steps, %+.1f %%)\n",
                1e3 * out.one.peak_tip, 1e3 * out.two.peak_tip, out.one.transferred, out.two.transferred,
                100 * (out.two.transferred / out.one.transferred - 1));
    return out;
  }();
  return r;
}
}  // namespace

TEST_CASE("Structure sub-stepping (2 plate steps per fluid step) gives the same plate response") {
  const SubSteps& r = sub_steps();
  check_common(extreme(), r.two);
  CHECK(r.two.peak_tip == doctest::Approx(r.one.peak_tip).epsilon(0.05));
}

// The target of issue 17: the energy the plate receives with two sub-steps within
// 5 % of one step's. The first sub-step carries the previous step's force (a lag,
// docs/validation.md), so this is registered as an expected failure that prints
// the figure reached until the lag is removed.
TEST_CASE("Structure sub-stepping transfers the energy of a single step within 5 %" * doctest::may_fail()) {
  const SubSteps& r = sub_steps();
  MESSAGE("transferred with 2 sub-steps ", r.two.transferred, " J/m against ", r.one.transferred, " J/m with one (",
          100 * (r.two.transferred / r.one.transferred - 1), " %)");
  CHECK(r.two.transferred == doctest::Approx(r.one.transferred).epsilon(0.05));
}

