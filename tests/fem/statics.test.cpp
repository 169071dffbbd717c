// Static checks of the elements: patch test, rigid rotation, cantilever (Q4 vs
// Q4Eas locking), large-deflection elastica against the exact solution.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <vector>

#include <sphfem/fem.hpp>

#include "elastica.hpp"

using S = sphfem::Space2d;
using sphfem::Index;
namespace fem = sphfem::fem;
using VectorX = Eigen::VectorXd;

namespace {

// Cantilever L x D, clamped at x = 0, parabolic shear P at x = L (plane stress).
template <class E>
double cantilever_tip(Index nx, Index ny) {
  const double L = 48, D = 12, P = 1000, I = D * D * D / 12;
  fem::Rectangle<S> r{.origin = {0, -D / 2}, .width = L, .height = D, .nx = nx, .ny = ny};
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::left));
  fem::Structure<S, E> s(fem::make_rectangle(r), {.E = 3e7, .nu = 0.3, .rho = 1, .plane = fem::Plane::stress}, c,
                         {.nonlinear = false});
  VectorX f = VectorX::Zero(s.num_dofs());
  s.add_edge_traction(f, r.edge_nodes(fem::Edge::right),
                      [&](const S::Vector& x) { return S::Vector(0, P / (2 * I) * (D * D / 4 - x.y() * x.y())); });
  const VectorX u = s.solve_static(f);
  return u[2 * s.mesh().nearest_node({L, 0}) + 1];
}

}  // namespace

TEST_CASE("Q4Eas cantilever tip deflection is within 1 percent of 0.0089 and Q4 locks") {
  const double ref = 0.0089;
  for (Index k : {1, 2, 4}) {
    const Index nx = 4 * k;
    const double eas = cantilever_tip<fem::Q4Eas<S>>(4 * k, k);
    const double q4 = cantilever_tip<fem::Q4<S>>(4 * k, k);
    MESSAGE(nx, " x ", k, " tip: Q4Eas ", eas, " (", eas / ref, "), Q4 ", q4, " (", q4 / ref, ")");
    if (k == 4) CHECK(std::abs(eas / ref - 1) < 0.01);
    if (k == 1) CHECK(q4 / ref < 0.8);  // shear locking on the coarse mesh
  }
}

namespace {

// MacNeal–Harder patch: a 0.24 x 0.12 rectangle cut into 5 distorted quads.
fem::Mesh<S> patch_mesh() {
  Eigen::Matrix<double, 2, Eigen::Dynamic> x(2, 8);
  x << 0, 0.24, 0.24, 0, 0.04, 0.18, 0.16, 0.08,  //
      0, 0, 0.12, 0.12, 0.02, 0.03, 0.08, 0.08;
  return fem::Mesh<S>(x, {{0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}, {4, 5, 6, 7}});
}

// Prescribes u = (F - I) X on the 4 outer nodes, solves, returns the largest
// interior-node error and the largest deviation of any Gauss-point stress from S = C E(F).
template <class E>
std::pair<double, double> patch(const Eigen::Matrix2d& F, bool nonlinear) {
  const fem::Mesh<S> mesh = patch_mesh();
  fem::Constraints<S> c;
  for (Index n = 0; n < 4; ++n) {
    const S::Vector u = (F - Eigen::Matrix2d::Identity()) * mesh.node(n);
    c.fix(n, 0, u.x()).fix(n, 1, u.y());
  }
  const fem::StVenantKirchhoff<S> mat{.E = 1e6, .nu = 0.25, .rho = 1};
  fem::Structure<S, E> s(mesh, mat, c, {.nonlinear = nonlinear});
  const VectorX u = s.solve_static(VectorX::Zero(s.num_dofs()), 1, {.force_tol = 1e-13, .displacement_tol = 1e-12});
  double err = 0;
  for (Index n = 4; n < 8; ++n)
    err = std::max(err, (u.segment<2>(2 * n) - (F - Eigen::Matrix2d::Identity()) * mesh.node(n)).cwiseAbs().maxCoeff());
  const Eigen::Matrix2d G = nonlinear ? Eigen::Matrix2d(0.5 * (F.transpose() * F - Eigen::Matrix2d::Identity()))
                                      : Eigen::Matrix2d(0.5 * (F + F.transpose()) - Eigen::Matrix2d::Identity());
  const Eigen::Vector3d Sref = mat.voigt() * Eigen::Vector3d(G(0, 0), G(1, 1), 2 * G(0, 1));
  double serr = 0;
  for (Index e = 0; e < 5; ++e)
    for (int q = 0; q < 4; ++q) serr = std::max(serr, (s.stress(u, e, q) - Sref).cwiseAbs().maxCoeff());
  return {err, serr / Sref.cwiseAbs().maxCoeff()};
}

}  // namespace

TEST_CASE_TEMPLATE("the distorted-mesh patch test is passed to round-off", E, fem::Q4<S>, fem::Q4Eas<S>) {
  Eigen::Matrix2d F;
  F << 1.001, 0.0005, 0.0005, 1.001;  // small strain, linear
  auto [e1, s1] = patch<E>(F, false);
  F << 1.2, 0.3, -0.1, 0.9;  // large homogeneous deformation, TL
  auto [e2, s2] = patch<E>(F, true);
  MESSAGE("linear: node error ", e1, " m, stress error ", s1, "; nonlinear: ", e2, " m, ", s2);
  CHECK(e1 < 1e-14);
  CHECK(s1 < 1e-10);
  CHECK(e2 < 1e-13);
  CHECK(s2 < 1e-10);
}

TEST_CASE_TEMPLATE("a 90 degree rigid rotation gives zero stress and a superposed rotation leaves S unchanged", E,
                   fem::Q4<S>, fem::Q4Eas<S>) {
  const fem::Mesh<S> mesh = patch_mesh();
  const fem::StVenantKirchhoff<S> mat{.E = 1e6, .nu = 0.3, .rho = 1};
  Eigen::Matrix2d R;
  R << 0, -1, 1, 0;
  Eigen::Matrix2d U;  // a stretch and shear
  U << 1.1, 0.05, 0.05, 0.95;
  auto prescribed = [&](const Eigen::Matrix2d& F) {
    fem::Constraints<S> c;
    for (Index n = 0; n < mesh.num_nodes(); ++n) {
      const S::Vector u = (F - Eigen::Matrix2d::Identity()) * mesh.node(n);
      c.fix(n, 0, u.x()).fix(n, 1, u.y());
    }
    return fem::Structure<S, E>(mesh, mat, c);
  };
  const auto rot = prescribed(R);
  double smax = 0;
  for (Index e = 0; e < 5; ++e)
    for (int q = 0; q < 4; ++q) smax = std::max(smax, rot.stress(rot.prescribed(), e, q).cwiseAbs().maxCoeff());
  MESSAGE("largest |S| under a 90 degree rotation: ", smax, " Pa (E = 1e6 Pa)");
  CHECK(smax < 1e-13 * mat.E);  // round-off
  CHECK(rot.internal_force(rot.prescribed()).cwiseAbs().maxCoeff() < 1e-13 * mat.E * 0.24);
  CHECK(rot.strain_energy(rot.prescribed()) < 1e-20 * mat.E);
  const auto a = prescribed(U), b = prescribed(R * U);
  for (Index e = 0; e < 5; ++e)
    CHECK((a.stress(a.prescribed(), e, 0) - b.stress(b.prescribed(), e, 0)).norm() < 1e-9 * 1e6);
}

TEST_CASE("large-deflection tip loads PL^2/EI = 1, 2, 5, 10 match the elastica within 0.1 percent") {
  // Reference: ../shared/data/elastica_tip_load.csv (Bisshopp & Drucker 1945).
  // Reached: at most 0.0054 % in v/L and 0.020 % in u/L (PL²/EI = 10, where the
  // table's 0.555 carries three digits); the bound is 5× the worst.
  const std::vector<std::array<double, 3>> ref = sphfem_test::elastica({1, 2, 5, 10});  // k, u/L, v/L
  REQUIRE(ref.size() == 4);
  const double L = 1, h = 0.01, E = 12 / (h * h * h);  // EI = 1 per metre depth
  fem::Rectangle<S> r{.origin = {0, -h / 2}, .width = L, .height = h, .nx = 50, .ny = 2};
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::left));
  fem::Structure<S, fem::Q4Eas<S>> s(fem::make_rectangle(r), {.E = E, .nu = 0, .rho = 1, .plane = fem::Plane::stress}, c);
  const Index tip = s.mesh().nearest_node({L, 0});
  for (const auto& [k, uref, vref] : ref) {
    VectorX f = VectorX::Zero(s.num_dofs());
    s.add_edge_traction(f, r.edge_nodes(fem::Edge::right), [&](const S::Vector&) { return S::Vector(0, -k / h); });
    const VectorX u = s.solve_static(f, int(2 * k) + 2);
    const double uh = -u[2 * tip] / L, v = -u[2 * tip + 1] / L;
    MESSAGE("PL^2/EI = ", k, ": v/L = ", v, " (ref ", vref, ", ", (v / vref - 1) * 100, " %), u/L = ", uh, " (ref ",
            uref, ", ", (uh / uref - 1) * 100, " %)");
    CHECK(std::abs(v / vref - 1) < 1e-3);
    CHECK(std::abs(uh / uref - 1) < 1e-3);
  }
}
