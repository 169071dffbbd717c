// The 3-D structure (issue 20, item 1 in part): hexahedral meshes (fem::make_block),
// the trilinear Hex8 and the enhanced-strain Hex8Eas, through the same Structure,
// Solver and modal analysis as the 2-D plates. Patch tests, rigid rotation,
// a cantilever against Timoshenko beam theory (the plain hexahedron shown locking),
// its first bending frequency against Euler–Bernoulli, the large-deflection
// elastica (../shared/data/elastica_tip_load.csv), and Newmark's energy in 3-D.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <vector>

#include <sphfem/fem.hpp>
#include <sphfem/fem/elements/hex8.hpp>

#include "elastica.hpp"

using S = sphfem::Space3d;
using V = S::Vector;
using sphfem::Index;
namespace fem = sphfem::fem;
using VectorX = Eigen::VectorXd;
using Hex = fem::Hex8<S>;
using Eas = fem::Hex8Eas<S>;
using Material = fem::StVenantKirchhoff<S>;

namespace {

// A 2 x 2 x 2 block of the unit cube with its centre node moved off the grid
// (every element distorted).
fem::Mesh<S> distorted_cube() {
  const fem::Block<S> b{.size = V(1, 1, 1), .nx = 2, .ny = 2, .nz = 2};
  fem::Mesh<S> m = fem::make_block(b);
  auto x = m.nodes();
  x.col(b.node(1, 1, 1)) += V(0.12, -0.08, 0.1);
  return fem::Mesh<S>(x, m.elements());
}

// Nodal weights of a uniform traction on face x_hi of a structured block: the
// product of the trapezoid weights along j and k (they sum to 1).
VectorX tip_face_load(const fem::Block<S>& b, Index dofs, int component, double force) {
  VectorX f = VectorX::Zero(dofs);
  for (Index k = 0; k <= b.nz; ++k)
    for (Index j = 0; j <= b.ny; ++j) {
      const double wj = (j == 0 || j == b.ny ? 0.5 : 1.0) / double(b.ny);
      const double wk = (k == 0 || k == b.nz ? 0.5 : 1.0) / double(b.nz);
      f[3 * b.node(b.nx, j, k) + component] += force * wj * wk;
    }
  return f;
}
double mean_tip(const fem::Block<S>& b, const VectorX& u, int component) {
  double s = 0;
  const std::vector<Index> face = b.face_nodes(fem::Face::x_hi);
  for (const Index n : face) s += u[3 * n + component];
  return s / double(face.size());
}
fem::Constraints<S> clamp_root(const fem::Block<S>& b) {
  fem::Constraints<S> c;
  c.clamp(b.face_nodes(fem::Face::x_lo));
  return c;
}

}  // namespace

TEST_CASE_TEMPLATE("Hexahedra: a uniform deformation of a distorted mesh is exact (patch test), small strain and large",
                   E, Hex, Eas) {
  const fem::Mesh<S> mesh = distorted_cube();
  const Material mat{.E = 1e6, .nu = 0.3, .rho = 1};
  Eigen::Matrix3d F;
  F << 1.05, 0.02, -0.01, 0.03, 0.97, 0.015, -0.02, 0.01, 1.04;
  const Index centre = 13;  // node (1, 1, 1), the only interior node
  for (const bool nonlinear : {false, true}) {
    fem::Constraints<S> c;
    for (Index n = 0; n < mesh.num_nodes(); ++n) {
      if (n == centre) continue;
      const V u = (F - Eigen::Matrix3d::Identity()) * mesh.node(n);
      for (int k = 0; k < 3; ++k) c.fix(n, k, u[k]);
    }
    const fem::Structure<S, E> st(mesh, mat, c, {.nonlinear = nonlinear});
    const VectorX u = st.solve_static(VectorX::Zero(st.num_dofs()), 1);
    const V want = (F - Eigen::Matrix3d::Identity()) * mesh.node(centre);
    const double err = (u.segment<3>(3 * centre) - want).norm();
    // The exact stress: S = C E(F), E the Green–Lagrange (or small) strain.
    const Eigen::Matrix3d H = F - Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d G = nonlinear ? Eigen::Matrix3d(0.5 * (H + H.transpose() + H.transpose() * H))
                                        : Eigen::Matrix3d(0.5 * (H + H.transpose()));
    Eigen::Matrix<double, 6, 1> Ev;
    Ev << G(0, 0), G(1, 1), G(2, 2), 2 * G(1, 2), 2 * G(0, 2), 2 * G(0, 1);
    const Eigen::Matrix<double, 6, 1> Sx = mat.voigt() * Ev;
    double serr = 0;
    for (Index e = 0; e < mesh.num_elements(); ++e)
      for (int q = 0; q < 8; ++q) serr = std::max(serr, (st.stress(u, e, q) - Sx).cwiseAbs().maxCoeff());
    MESSAGE((nonlinear ? "large strain" : "small strain"), ": centre node error ", err, " m, largest stress error ", serr,
            " Pa of ", Sx.cwiseAbs().maxCoeff(), " Pa");
    CHECK(err < 1e-12);
    CHECK(serr < 1e-8 * Sx.cwiseAbs().maxCoeff());
  }
}

TEST_CASE_TEMPLATE("Hexahedra: a rigid 90 degree rotation gives no stress, no force and no energy", E, Hex, Eas) {
  const fem::Mesh<S> mesh = distorted_cube();
  const Material mat{.E = 1e6, .nu = 0.3, .rho = 1};
  Eigen::Matrix3d R;
  R << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  fem::Constraints<S> c;
  for (Index n = 0; n < mesh.num_nodes(); ++n) {
    const V u = (R - Eigen::Matrix3d::Identity()) * mesh.node(n);
    for (int k = 0; k < 3; ++k) c.fix(n, k, u[k]);
  }
  const fem::Structure<S, E> st(mesh, mat, c);
  double smax = 0;
  for (Index e = 0; e < mesh.num_elements(); ++e)
    for (int q = 0; q < 8; ++q) smax = std::max(smax, st.stress(st.prescribed(), e, q).cwiseAbs().maxCoeff());
  MESSAGE("largest |S| under a 90 degree rotation: ", smax, " Pa (E = 1e6 Pa)");
  CHECK(smax < 1e-12 * mat.E);
  CHECK(st.internal_force(st.prescribed()).cwiseAbs().maxCoeff() < 1e-12 * mat.E);
  CHECK(st.strain_energy(st.prescribed()) < 1e-20 * mat.E);
}

TEST_CASE("Hexahedra: a cantilever under a tip load against Timoshenko beam theory; Hex8Eas within 1 % at 2 elements "
          "through the thickness, Hex8 locks") {
  // L = 1 m, width b = 0.1 m, thickness t = 0.05 m (bending about y), nu = 0 (no
  // anticlastic or clamp effects), nx x 1 x 2 elements; small strain.
  const double L = 1, b = 0.1, t = 0.05, E = 1e7, P = 1.0;
  const Material mat{.E = E, .nu = 0, .rho = 1000};
  const double I = b * t * t * t / 12, G = E / 2, kappa = 5.0 / 6.0;
  const double theory = P * L * L * L / (3 * E * I) + P * L / (kappa * G * b * t);
  for (const Index nx : {40, 10}) {
    const fem::Block<S> blk{.size = V(L, b, t), .nx = nx, .ny = 1, .nz = 2};
    auto tip = [&](auto tag) {
      using El = decltype(tag);
      const fem::Structure<S, El> st(fem::make_block(blk), mat, clamp_root(blk), {.nonlinear = false});
      const VectorX u = st.solve_static(tip_face_load(blk, st.num_dofs(), 2, P), 1);
      return mean_tip(blk, u, 2);
    };
    const double eas = tip(Eas{}), plain = tip(Hex{});
    MESSAGE(nx, " x 1 x 2 elements: tip deflection Hex8Eas ", eas * 1e3, " mm, Hex8 ", plain * 1e3, " mm, Timoshenko ",
            theory * 1e3, " mm (", (eas / theory - 1) * 100, " %, ", (plain / theory - 1) * 100, " %)");
    CHECK(std::abs(eas / theory - 1) < 0.01);
    // Shear locking, worse for the longer elements (aspect 1 at 40, 4 at 10).
    CHECK(plain < (nx == 40 ? 0.95 : 0.7) * theory);
  }
}

TEST_CASE("Hexahedra: the first bending frequency of a clamped strip against Euler-Bernoulli within 1 %") {
  const double L = 1, b = 0.1, t = 0.05, E = 1e7, rho = 1000;
  const fem::Block<S> blk{.size = V(L, b, t), .nx = 40, .ny = 1, .nz = 2};
  const fem::Structure<S, Eas> st(fem::make_block(blk), Material{.E = E, .nu = 0, .rho = rho}, clamp_root(blk),
                                  {.nonlinear = false});
  const double I = b * t * t * t / 12, A = b * t, beta = 1.875104068711961;
  const double theory = beta * beta * std::sqrt(E * I / (rho * A * L * L * L * L));
  const double w = st.natural_frequencies(1)[0];
  MESSAGE("first frequency ", w / (2 * M_PI), " Hz, Euler-Bernoulli ", theory / (2 * M_PI), " Hz (", (w / theory - 1) * 100,
          " %)");
  CHECK(std::abs(w / theory - 1) < 0.01);
}

TEST_CASE("Hexahedra: a square plate clamped on its four edges under uniform pressure against Kirchhoff within 3 %") {
  // a = 1 m, t = 0.02 m (a/t = 50), nu = 0.3, 20 x 20 x 2 Hex8Eas, small strain;
  // Kirchhoff: w_centre = 0.00126 q a^4 / D (Timoshenko & Woinowsky-Krieger, table 35).
  const double a = 1, t = 0.02, E = 1e7, nu = 0.3, q = 10.0;
  const fem::Block<S> blk{.size = V(a, a, t), .nx = 20, .ny = 20, .nz = 2};
  fem::Constraints<S> c;
  for (const fem::Face f : {fem::Face::x_lo, fem::Face::x_hi, fem::Face::y_lo, fem::Face::y_hi}) c.clamp(blk.face_nodes(f));
  const fem::Structure<S, Eas> st(fem::make_block(blk), Material{.E = E, .nu = nu, .rho = 1000}, c, {.nonlinear = false});
  VectorX f = VectorX::Zero(st.num_dofs());
  for (Index j = 0; j <= blk.ny; ++j)
    for (Index i = 0; i <= blk.nx; ++i) {
      const double wi = (i == 0 || i == blk.nx ? 0.5 : 1.0) / double(blk.nx), wj = (j == 0 || j == blk.ny ? 0.5 : 1.0) / double(blk.ny);
      f[3 * blk.node(i, j, blk.nz) + 2] = -q * a * a * wi * wj;
    }
  const VectorX u = st.solve_static(f, 1);
  const double D = E * t * t * t / (12 * (1 - nu * nu)), theory = 0.00126 * q * a * a * a * a / D;
  double w = 0;
  for (Index k = 0; k <= blk.nz; ++k) w -= u[3 * blk.node(blk.nx / 2, blk.ny / 2, k) + 2] / double(blk.nz + 1);
  MESSAGE("centre deflection ", w * 1e3, " mm, Kirchhoff ", theory * 1e3, " mm (", (w / theory - 1) * 100, " %)");
  CHECK(std::abs(w / theory - 1) < 0.03);
}

TEST_CASE("Hexahedra: large-deflection tip loads PL^2/EI = 1, 2, 5 match the elastica within 1 %") {
  const std::vector<std::array<double, 3>> ref = sphfem_test::elastica({1, 2, 5});  // k, u/L, v/L
  REQUIRE(ref.size() == 3);
  const double L = 1, b = 0.02, t = 0.01, E = 12 / (b * t * t * t);  // EI = 1
  const fem::Block<S> blk{.origin = V(0, -b / 2, -t / 2), .size = V(L, b, t), .nx = 50, .ny = 1, .nz = 2};
  const fem::Structure<S, Eas> st(fem::make_block(blk), Material{.E = E, .nu = 0, .rho = 1}, clamp_root(blk));
  for (const auto& [k, uref, vref] : ref) {
    const VectorX u = st.solve_static(tip_face_load(blk, st.num_dofs(), 2, -k), int(2 * k) + 2);
    const double uh = -mean_tip(blk, u, 0) / L, v = -mean_tip(blk, u, 2) / L;
    MESSAGE("PL^2/EI = ", k, ": v/L = ", v, " (ref ", vref, ", ", (v / vref - 1) * 100, " %), u/L = ", uh, " (ref ", uref,
            ", ", (uh / uref - 1) * 100, " %)");
    CHECK(std::abs(v / vref - 1) < 0.01);
    CHECK(std::abs(uh / uref - 1) < 0.01);
  }
}

TEST_CASE("Hexahedra: Newmark's trapezoidal rule keeps the energy of a free 3-D vibration (the 2-D Solver, unchanged)") {
  const double L = 1, b = 0.1, t = 0.05;
  const fem::Block<S> blk{.size = V(L, b, t), .nx = 10, .ny = 1, .nz = 2};
  fem::Solver<S, Eas, fem::Newmark> s(fem::Structure<S, Eas>(fem::make_block(blk), Material{.E = 1e7, .nu = 0.3, .rho = 1000},
                                                             clamp_root(blk), {.nonlinear = false}));
  const double dt = 1e-3;
  const VectorX load = tip_face_load(blk, s.num_dofs(), 2, 5.0);
  double peak = 0, worst = 0, algorithmic = 0;
  for (int n = 0; n < 400; ++n) {
    s.step(dt, n < 20 ? load : VectorX::Zero(s.num_dofs()));
    const fem::Energy e = s.energy();
    peak = std::max(peak, e.kinetic + e.strain);
    worst = std::max(worst, std::abs(e.kinetic + e.strain + e.dissipated + e.algorithmic - e.initial - e.external_work));
    algorithmic = std::max(algorithmic, std::abs(e.algorithmic));
  }
  MESSAGE("peak mechanical energy ", peak, " J; largest balance residual ", worst, " J; largest |algorithmic| ", algorithmic,
          " J");
  REQUIRE(peak > 0);
  CHECK(worst < 1e-9 * peak);
  CHECK(algorithmic < 1e-9 * peak);
}
