#pragma once
// Small coupled scenes shared by the coupling validation tests (not a test program itself).
#include <cmath>
#include <memory>
#include <optional>
#include <type_traits>
#include <utility>

#include <sphfem/contact.hpp>
#include <sphfem/fem.hpp>
#include <sphfem/scenes/paper.hpp>
#include <sphfem/sph.hpp>

namespace scenes {
using S = sphfem::Space2d;
using sphfem::Index;
using V = S::Vector;
using VectorX = Eigen::VectorXd;
namespace sph = sphfem::sph;
namespace fem = sphfem::fem;
namespace ct = sphfem::contact;

using Fluid = sph::Fluid<S>;
using Plate = fem::Solver<S, fem::Q4Eas<S>, fem::WilsonTheta, fem::RayleighModal>;
using Coupled = ct::CoupledSystem<Fluid, Plate>;
/// The same plate with the neo-Hookean stress law (for very soft plates).
using NeoHookeanPlate = fem::Solver<S, fem::Q4Eas<S, fem::NeoHookeanLaw>, fem::WilsonTheta, fem::RayleighModal>;

/// Fluid energy: kinetic + gravitational (above y = 0) + Tait compression energy
/// m ∫_{ρ0}^{ρ} P/ρ'² dρ', J per m of depth.
inline double fluid_energy(const Fluid& f) {
  const auto& pa = f.particles();
  const auto x = pa.x();
  const auto v = pa.v();
  const auto rho = pa.rho();
  const auto m = pa.m();
  const sph::Tait& eos = f.eos();
  const double B = eos.b(), r0 = eos.rho0, gam = eos.gamma;
  double e = 0;
  for (Index i = 0; i < pa.size(); ++i) {
    const double r = rho[i];
    const double internal = B * ((std::pow(r / r0, gam - 1) / r0 - 1 / r0) / (gam - 1) + 1 / r - 1 / r0);
    e += m[i] * (0.5 * v.col(i).squaredNorm() - f.gravity().dot(x.col(i)) + internal);
  }
  return e;
}

/// Structure energy: kinetic + strain + gravitational potential of its nodes (lumped), J per m.
template <class P>
double structure_energy(const P& p, const V& g) {
  const fem::Energy e = p.energy();
  const VectorX nm = p.structure().lumped_mass();
  double pe = 0;
  for (Index n = 0; n < p.num_nodes(); ++n) pe -= nm[2 * n] * g.dot(p.node_position(n) - p.structure().mesh().node(n));
  return e.kinetic + e.strain + pe;
}

/// The paper's plate (sphfem/scenes/paper.hpp), built once for the defaults below.
inline const sphfem::scenes::Plate& paper() {
  static const sphfem::scenes::Plate p = sphfem::scenes::paper_plate();
  return p;
}

/// Clamped plate meshed as a rectangle. The defaults are the paper's plate with its
/// base at the origin; a test states what it changes as overrides.
struct PlateSpec {
  V origin{0, 0};
  double width = paper().shape.width, height = paper().shape.height;
  Index nx = paper().nx, ny = paper().ny;
  double E = paper().material.E, nu = paper().material.nu, rho = paper().material.rho, zeta = paper().damping.zeta;
  bool clamp_bottom = true;  // else clamp left and right ends
  // The tank (floor and side walls, fem::RigidWalls) keeps the plate's nodes inside.
  std::optional<sphfem::Box<S>> tank_walls = std::nullopt;
};

/// The coupled tests' plate: the paper's plate cut to 80 mm and meshed 4 × 16,
/// clamped at x = 2L = 0.292 m in the smaller Koshizuka-type tank of `DamBreakSpec`
/// (docs/validation.md).
inline PlateSpec coarse_plate() {
  PlateSpec p;
  p.origin = V(2 * 0.146, 0);
  p.height = 0.08;
  p.ny = 16;
  return p;
}

template <class P = Plate>
P make_plate(const PlateSpec& s) {
  using Structure = std::remove_cvref_t<decltype(std::declval<P&>().structure())>;
  fem::Rectangle<S> r{.origin = s.origin, .width = s.width, .height = s.height, .nx = s.nx, .ny = s.ny};
  fem::Constraints<S> c;
  if (s.clamp_bottom) c.clamp(r.edge_nodes(fem::Edge::bottom));
  else c.clamp(r.edge_nodes(fem::Edge::left)).clamp(r.edge_nodes(fem::Edge::right));
  Structure st(fem::make_rectangle(r), {.E = s.E, .nu = s.nu, .rho = s.rho}, c);
  if (s.tank_walls) {
    fem::RigidWalls<S> w{.box = *s.tank_walls};
    w.walls = {true, true, true, false};  // sides and floor; open top
    st.set_walls(w);
  }
  using Integrator = std::remove_cvref_t<decltype(std::declval<P&>().integrator())>;  // default-constructed
  return P(std::move(st), Integrator{}, fem::RayleighModal{.zeta = s.zeta});
}

}  // namespace scenes

namespace scenes {

/// A small dam break on a plate clamped at the bottom of the tank (Koshizuka-type
/// tank, L = 0.146 m: column L × 2L, tank 4L wide, plate at x = 2L).
struct DamBreakSpec {
  double dx = 0.146 / 15;
  double column_w = 0.146, column_h = 0.292;
  double column_x = 0;        // left edge of the water block, m
  double tank_w = 4 * 0.146, tank_h = 0.5;
  V v0 = V::Zero();           // initial velocity of the block, m/s
  double c0 = 0;              // 0: 10 √(2 g H)
  bool with_plate = true;
  bool plate_gravity = false;
  PlateSpec plate = coarse_plate();
  double end_time = 0.25;
  double cfl = 0.2;           // fixed dt = cfl h / (c0 + |v0|)
  int structure_substeps = 1;
};

struct DamBreakResult {
  double worst_penetration = 0;   // m
  Index inside_total = 0;         // particle-steps that ended inside the plate (the driver's nearest-face check)
  long long crossings = 0;        // boundary crossings of the plate, particles followed by id (contact::CrossingDetector)
  long long inside_by_id = 0;     // particle-steps inside the deformed plate outline (ray casting, no depth limit)
  long long steps_with_inside = 0;
  double worst_balance = 0;       // max |F_f + F_s| / max(|F_f|, 1 N)
  double worst_energy_excess = 0; // max over steps of (E(t) - E(0)) / E_scale
  double structure_excess = 0;    // max over steps of (KE + strain - W_contact) / E_scale
  double excess_J = 0;            // max over steps of E(t) - E(0), fluid + structure, J/m
  double structure_excess_J = 0;  // max over steps of KE + strain - W_contact, J/m (>= 0: 0 at the start)
  double peak_plate_energy = 0;   // max over steps of the plate's KE + strain, J/m
  double max_residual_J = 0;      // max over steps of |fem::Energy::residual()| (the structure's balance), J/m
  double algorithmic_J = 0;       // the structural integrator's own dissipation at the end, J/m
  double transferred = 0;         // J/m
  double external_work = 0;       // the structure's own external-work bookkeeping, J/m
  double peak_tip = 0;            // max |tip displacement|, m
  double max_contact_force = 0;   // N/m
  long long steps = 0;
  Index particles = 0;
  bool finite = true;
  int max_passes = 0;
  long long unconverged = 0;
};

template <class P = Plate, class Observe>
DamBreakResult run_dam_break(const DamBreakSpec& s, Observe&& observe) {
  const double g = 9.81;
  const double c0 = s.c0 > 0 ? s.c0 : sph::default_sound_speed(g, s.column_h);
  const sph::Tait eos{.rho0 = 1000, .c0 = c0, .gamma = 7};
  sph::FluidParams<S> fp{.h = 1.33 * s.dx, .dx = s.dx, .gravity = V(0, -g),
                         .tank = {.box = sphfem::Box<S>{V(0, 0), V(s.tank_w, s.tank_h)}}};
  auto water = sph::water_block(sphfem::Box<S>{V(s.column_x, 0), V(s.column_x + s.column_w, s.column_h)}, s.dx, eos, g);
  for (Index i = 0; i < water.size(); ++i) water.v().col(i) = s.v0;
  Fluid fluid(std::move(water), fp, eos);
  P plate = make_plate<P>(s.plate);
  ct::CoupledSystem<Fluid, P> sys(fluid, plate, ct::ContactMechanics<S>{}, ct::CoupledParams{.structure_substeps = s.structure_substeps});
  if (s.plate_gravity) sys.set_structure_load(plate.structure().body_force(V(0, -g)));
  const Index tip = plate.nearest_node(s.plate.origin + V(0.5 * s.plate.width, s.plate.height));
  const double dt = s.cfl * fp.h / (c0 + s.v0.norm());
  DamBreakResult r;
  r.particles = fluid.particles().size();
  const double e0 = fluid_energy(fluid) + structure_energy(plate, V(0, -g));
  ct::CrossingDetector<S> crossing;
  if (s.with_plate) (void)crossing.observe(fluid, plate);
  // Energy scale: the initial kinetic energy plus the potential energy above the floor.
  double e_scale = 0;
  {
    const auto& pa = fluid.particles();
    for (Index i = 0; i < pa.size(); ++i)
      e_scale += pa.m()[i] * (0.5 * pa.v().col(i).squaredNorm() + g * pa.x()(1, i));
  }
  while (fluid.time() < s.end_time) {
    if (!s.with_plate) {
      fluid.step(dt);
      observe(fluid, plate, nullptr);
      continue;
    }
    const auto rec = sys.step(dt);
    (void)crossing.observe(fluid, plate);
    observe(fluid, plate, &rec);
    const double f = rec.force_on_fluid.norm();
    r.max_contact_force = std::max(r.max_contact_force, f);
    r.worst_balance = std::max(r.worst_balance, (rec.force_on_fluid + rec.force_on_structure).norm() / std::max(f, 1.0));
    r.worst_penetration = std::max(r.worst_penetration, rec.max_penetration);
    r.inside_total += rec.particles_inside;
    r.steps_with_inside += rec.particles_inside > 0;
    r.max_passes = std::max(r.max_passes, rec.passes);
    r.unconverged += !rec.converged;
    const double e = fluid_energy(fluid) + structure_energy(plate, V(0, -g));
    r.worst_energy_excess = std::max(r.worst_energy_excess, (e - e0) / e_scale);
    r.excess_J = std::max(r.excess_J, e - e0);
    const fem::Energy es = plate.energy();
    r.structure_excess = std::max(r.structure_excess, (es.kinetic + es.strain - es.external_work) / e_scale);
    r.structure_excess_J = std::max(r.structure_excess_J, es.kinetic + es.strain - es.external_work);
    r.peak_plate_energy = std::max(r.peak_plate_energy, es.kinetic + es.strain);
    r.max_residual_J = std::max(r.max_residual_J, std::abs(es.residual()));
    r.peak_tip = std::max(r.peak_tip, plate.node_displacement(tip).norm());
    r.finite = r.finite && std::isfinite(e);
  }
  r.crossings = crossing.total_crossings();
  r.inside_by_id = crossing.total_inside();
  r.transferred = sys.transferred_energy();
  r.external_work = plate.energy().external_work;
  r.algorithmic_J = plate.energy().algorithmic;
  r.steps = fluid.step_count();
  return r;
}

template <class P = Plate>
DamBreakResult run_dam_break(const DamBreakSpec& s) {
  return run_dam_break<P>(s, [](const Fluid&, const P&, auto) {});
}

}  // namespace scenes
