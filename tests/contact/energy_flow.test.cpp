// Where the fluid's work on the plate goes. The paper's contact force, held as a
// constant acceleration over the step (ContactKick::held_over_step), bounces each
// contact particle off the plate and makes the force alternate from step to step;
// that Nyquist-frequency load pumps the plate's highest modes, which Newmark's
// average acceleration keeps and Wilson-θ quietly removes. The default kick before
// the drift stops the particle on the surface instead. These tests measure both.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "scenes.hpp"

using namespace scenes;

namespace {

using NewmarkPlate = fem::Solver<S, fem::Q4Eas<S>, fem::Newmark, fem::RayleighModal>;

// ---- a column at rest on a stiff plate: the step-to-step contact force ----------

struct Resting {
  double mean_force = 0;   // mean vertical force on the fluid over the second half, N/m
  double rms_jump = 0;     // rms of the step-to-step change of that force, N/m
  double weight = 0;       // the water's weight, N/m
};

Resting resting_column(ct::ContactKick kick) {
  const double g = 9.81, H = 1.0, W = 0.5, thick = 0.05, dx = 0.025;
  const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(g, H), .gamma = 7};
  sph::FluidParams<S> fp{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g),
                         .tank = {.box = sphfem::Box<S>{V(0, -3 * thick), V(W, H + 0.5)}}};
  Fluid fluid(sph::water_block(sphfem::Box<S>{V(0, 0), V(W, H)}, dx, eos, g), fp, eos);
  Plate plate = make_plate({.origin = V(0, -thick), .width = W, .height = thick, .nx = 10, .ny = 2, .E = 67.5e9,
                            .nu = 0.34, .rho = 2700, .zeta = 0.0, .clamp_bottom = false});
  Coupled sys(fluid, plate, ct::ContactMechanics<S>({.kick = kick}));
  const double dt = 0.25 * fp.h / eos.c0, end = 0.2;
  Resting r;
  r.weight = 1000 * g * H * W;
  double prev = 0, sum = 0, sum2 = 0;
  long long n = 0;
  while (fluid.time() < end) {
    const auto rec = sys.step(dt);
    const double f = rec.force_on_fluid.y();
    if (fluid.time() > 0.5 * end) {
      sum += f;
      sum2 += (f - prev) * (f - prev);
      ++n;
    }
    prev = f;
  }
  r.mean_force = sum / static_cast<double>(n);
  r.rms_jump = std::sqrt(sum2 / static_cast<double>(n));
  return r;
}

// ---- a dam break on the paper's 10 mm plate, undamped -----------------------------

struct Flow {
  double peak_plate = 0;      // largest kinetic + strain energy, J/m
  double final_plate = 0;     // kinetic + strain at the end, J/m
  double transferred = 0;     // work of the fluid on the plate, J/m
  double algorithmic = 0;     // the integrator's own dissipation, J/m
  double max_residual = 0;    // largest |fem::Energy::residual()|, J/m
  double peak_high = 0;       // largest kinetic energy in the dry modes above 1 kHz, J/m
  double max_over_work = 0;   // largest (plate energy − work done on it), J/m
  double peak_tip = 0;        // m
  long long unconverged = 0;
};

template <class P>
Flow dam_break(P plate, ct::ContactKick kick) {
  DamBreakSpec s;
  s.dx = 0.146 / 16;
  const double g = 9.81;
  const double c0 = sph::default_sound_speed(g, s.column_h);
  const sph::Tait eos{.rho0 = 1000, .c0 = c0, .gamma = 7};
  sph::FluidParams<S> fp{.h = 1.33 * s.dx, .dx = s.dx, .gravity = V(0, -g),
                         .tank = {.box = sphfem::Box<S>{V(0, 0), V(s.tank_w, s.tank_h)}}};
  Fluid fluid(sph::water_block(sphfem::Box<S>{V(0, 0), V(s.column_w, s.column_h)}, s.dx, eos, g), fp, eos);
  ct::CoupledSystem<Fluid, P> sys(fluid, plate, ct::ContactMechanics<S>({.kick = kick}));
  sys.set_structure_load(plate.structure().body_force(V(0, -g)));
  const fem::ModalEnergy<std::remove_cvref_t<decltype(plate.structure())>> modal(plate.structure(), 1000.0);
  const Index tip = plate.nearest_node(s.plate.origin + V(0.5 * s.plate.width, s.plate.height));
  const double dt = 0.2 * fp.h / c0;
  Flow r;
  while (fluid.time() < 0.35) {
    const auto rec = sys.step(dt);
    r.unconverged += !rec.converged;
    const fem::Energy e = plate.energy();
    const double mech = e.kinetic + e.strain - e.initial;
    r.peak_plate = std::max(r.peak_plate, mech);
    r.max_residual = std::max(r.max_residual, std::abs(e.residual()));
    r.max_over_work = std::max(r.max_over_work, mech - e.external_work);
    r.peak_high = std::max(r.peak_high, modal.split(plate.velocity()).high);
    r.peak_tip = std::max(r.peak_tip, plate.node_displacement(tip).norm());
  }
  const fem::Energy e = plate.energy();
  r.final_plate = e.kinetic + e.strain - e.initial;
  r.transferred = sys.transferred_energy();
  r.algorithmic = e.algorithmic;
  return r;
}

// The coupled tests' plate without damping: what the flow gives it, the plate keeps.
PlateSpec undamped_plate() {
  PlateSpec p = coarse_plate();
  p.zeta = 0.0;
  return p;
}

Flow newmark_run(ct::ContactKick kick) {
  static Flow kick_run;  // shared by two test cases (the suite's longest run)
  static bool kick_done = false;
  if (kick == ct::ContactKick::before_drift && kick_done) return kick_run;
  const Flow f = dam_break(make_plate<NewmarkPlate>(undamped_plate()), kick);
  if (kick == ct::ContactKick::before_drift) {
    kick_run = f;
    kick_done = true;
  }
  return f;
}
Flow wilson_run(ct::ContactKick kick) {
  return dam_break(make_plate<Plate>(undamped_plate()), kick);
}

void report(const std::string& name, const Flow& f) {
  MESSAGE(name, ": peak plate energy ", f.peak_plate, " J/m (final ", f.final_plate, "), transferred ", f.transferred,
          " J/m, algorithmic ", f.algorithmic, " J/m, max |residual| ", f.max_residual, " J/m, peak kinetic above 1 kHz ",
          f.peak_high, " J/m, max(plate energy - work) ", f.max_over_work, " J/m, peak tip ", 1e3 * f.peak_tip,
          " mm, unconverged steps ", f.unconverged);
}

}  // namespace

TEST_CASE("A column at rest on a plate: the held force alternates from step to step, the kick before the drift does not") {
  const Resting held = resting_column(ct::ContactKick::held_over_step);
  const Resting kick = resting_column(ct::ContactKick::before_drift);
  MESSAGE("held over the step: mean force ", held.mean_force, " N/m (weight ", held.weight, "), rms step-to-step change ",
          held.rms_jump, " N/m");
  MESSAGE("kick before the drift: mean force ", kick.mean_force, " N/m (weight ", kick.weight,
          "), rms step-to-step change ", kick.rms_jump, " N/m");
  // Both carry the weight (the column settles on the plate).
  CHECK(held.mean_force == doctest::Approx(held.weight).epsilon(0.02));
  CHECK(kick.mean_force == doctest::Approx(kick.weight).epsilon(0.02));
  CHECK(kick.rms_jump < 0.1 * held.rms_jump);
}

TEST_CASE("Undamped dam break on the 10 mm plate: with the kick before the drift Newmark keeps what the fluid gives and agrees with Wilson-theta") {
  const Flow nm = newmark_run(ct::ContactKick::before_drift);
  const Flow wt = wilson_run(ct::ContactKick::before_drift);
  report("Newmark 1/2, kick before the drift", nm);
  report("Wilson-theta 1.42, kick before the drift", wt);
  CHECK(nm.unconverged == 0);
  CHECK(wt.unconverged == 0);
  // Newmark has no algorithmic dissipation: the plate holds what was done on it.
  CHECK(std::abs(nm.algorithmic) < 1e-4 * nm.peak_plate);
  CHECK(nm.max_residual < 0.01 * nm.peak_plate);
  CHECK(nm.max_over_work < 0.01 * nm.peak_plate);
  // Same physics either way: peak plate energy within 10 %.
  CHECK(nm.peak_plate == doctest::Approx(wt.peak_plate).epsilon(0.10));
  CHECK(nm.peak_tip == doctest::Approx(wt.peak_tip).epsilon(0.05));
}

TEST_CASE("Undamped dam break on the 10 mm plate: the held force pumps Newmark's high modes") {
  const Flow held = newmark_run(ct::ContactKick::held_over_step);
  const Flow kick = newmark_run(ct::ContactKick::before_drift);
  report("Newmark 1/2, held over the step", held);
  report("Newmark 1/2, kick before the drift", kick);
  CHECK(held.peak_high > 3 * kick.peak_high);  // 15.6 times here
  CHECK(held.final_plate > 1.5 * kick.final_plate);  // 2.4 times here
}
