#pragma once
// Small coupled scenes shared by the coupling validation tests (not a test program itself).
#include <cmath>
#include <memory>

#include <sphfem/contact.hpp>
#include <sphfem/fem.hpp>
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
inline double structure_energy(const Plate& p, const V& g) {
  const fem::Energy e = p.energy();
  const VectorX nm = p.structure().lumped_mass();
  double pe = 0;
  for (Index n = 0; n < p.num_nodes(); ++n) pe -= nm[2 * n] * g.dot(p.node_position(n) - p.structure().mesh().node(n));
  return e.kinetic + e.strain + pe;
}

/// Clamped plate meshed as a rectangle.
struct PlateSpec {
  V origin{0, 0};
  double width = 0.01, height = 0.1;
  Index nx = 4, ny = 30;
  double E = 5e6, nu = 0.45, rho = 1300, zeta = 0.12;
  bool clamp_bottom = true;  // else clamp left and right ends
};

inline Plate make_plate(const PlateSpec& s) {
  fem::Rectangle<S> r{.origin = s.origin, .width = s.width, .height = s.height, .nx = s.nx, .ny = s.ny};
  fem::Constraints<S> c;
  if (s.clamp_bottom) c.clamp(r.edge_nodes(fem::Edge::bottom));
  else c.clamp(r.edge_nodes(fem::Edge::left)).clamp(r.edge_nodes(fem::Edge::right));
  fem::Structure<S, fem::Q4Eas<S>> st(fem::make_rectangle(r), {.E = s.E, .nu = s.nu, .rho = s.rho}, c);
  return Plate(std::move(st), fem::WilsonTheta{}, fem::RayleighModal{.zeta = s.zeta});
}

}  // namespace scenes
