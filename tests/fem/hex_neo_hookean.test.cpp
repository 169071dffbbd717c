// The neo-Hookean law in 3-D and the hexahedra with it (issue 20, item 1): the law's
// stress and tangent are the derivatives of its energy and reduce to the
// plane-strain law; the elements' force and tangent are consistent with their
// energy at a large deformation; a block squeezed to 40 % of its height by a dead
// load takes the exact homogeneous shape (St Venant–Kirchhoff finds no
// equilibrium under that load); at small load the law equals St
// Venant–Kirchhoff, and a thin cantilever follows the elastica.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include <sphfem/fem.hpp>
#include <sphfem/fem/elements/hex8.hpp>

#include "consistency.hpp"
#include "elastica.hpp"

using S = sphfem::Space3d;
using V = S::Vector;
using sphfem::Index;
namespace fem = sphfem::fem;
using VectorX = Eigen::VectorXd;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Material = fem::StVenantKirchhoff<S>;
using NhHex = fem::Hex8<S, fem::NeoHookeanLaw>;
using NhEas = fem::Hex8Eas<S, fem::NeoHookeanLaw>;

namespace {

double energy(const Mat6& C, const Vec6& e) {
  Vec6 s;
  Mat6 ct;
  double w = 0;
  REQUIRE(fem::NeoHookeanLaw::evaluate(C, e, s, ct, w));
  return w;
}

fem::Constraints<S> clamp_root(const fem::Block<S>& b) {
  fem::Constraints<S> c;
  c.clamp(b.face_nodes(fem::Face::x_lo));
  return c;
}

}  // namespace

TEST_CASE("NeoHookeanLaw in 3-D: S = dW/dE and Ct = dS/dE by central differences; Ct = C at E = 0; the plane-strain "
          "law when E_33 = E_23 = E_13 = 0") {
  const Mat6 C = Material{.E = 1e4, .nu = 0.45, .rho = 1}.voigt();
  Vec6 e;
  e << -0.21, 0.13, 0.08, -0.11, 0.07, 0.17;  // Voigt, engineering shear: a large strain
  Vec6 s;
  Mat6 ct;
  double w = 0;
  REQUIRE(fem::NeoHookeanLaw::evaluate(C, e, s, ct, w));
  const double h = 1e-6;
  double worst_s = 0, worst_ct = 0;
  for (int b = 0; b < 6; ++b) {
    Vec6 ep = e, em = e;
    ep[b] += h;
    em[b] -= h;
    // dW/dE_b is S_b for the normal strains and for the engineering shears alike.
    worst_s = std::max(worst_s, std::abs((energy(C, ep) - energy(C, em)) / (2 * h) - s[b]) / s.cwiseAbs().maxCoeff());
    Vec6 sp, sm;
    Mat6 tmp;
    double wt = 0;
    REQUIRE(fem::NeoHookeanLaw::evaluate(C, ep, sp, tmp, wt));
    REQUIRE(fem::NeoHookeanLaw::evaluate(C, em, sm, tmp, wt));
    worst_ct = std::max(worst_ct, ((sp - sm) / (2 * h) - ct.col(b)).cwiseAbs().maxCoeff() / C.cwiseAbs().maxCoeff());
  }
  MESSAGE("largest mismatch: S vs dW/dE ", worst_s, ", Ct vs dS/dE ", worst_ct, " (relative)");
  CHECK(worst_s < 1e-7);
  CHECK(worst_ct < 1e-7);
  CHECK((ct - ct.transpose()).norm() < 1e-12 * C.norm());

  REQUIRE(fem::NeoHookeanLaw::evaluate(C, Vec6(Vec6::Zero()), s, ct, w));
  CHECK((ct - C).norm() < 1e-12 * C.norm());
  CHECK(s.norm() < 1e-12 * C.norm());
  CHECK(w == 0.0);

  // In-plane strain only: the 2-D plane-strain law, with S_33 = λ ln J (C_33 = 1).
  const fem::StVenantKirchhoff<sphfem::Space2d> m2{.E = 1e4, .nu = 0.45, .rho = 1};
  const Eigen::Matrix3d C2 = m2.voigt();
  const Eigen::Vector3d e2(-0.21, 0.13, 0.17);
  Eigen::Vector3d s2;
  Eigen::Matrix3d ct2;
  double w2 = 0;
  REQUIRE(fem::NeoHookeanLaw::evaluate(C2, e2, s2, ct2, w2));
  Vec6 e3 = Vec6::Zero();
  e3 << e2[0], e2[1], 0, 0, 0, e2[2];
  REQUIRE(fem::NeoHookeanLaw::evaluate(C, e3, s, ct, w));
  const std::array<int, 3> map{0, 1, 5};
  double worst_plane = 0;
  for (int a = 0; a < 3; ++a) {
    worst_plane = std::max(worst_plane, std::abs(s[map[a]] - s2[a]) / s2.cwiseAbs().maxCoeff());
    for (int b = 0; b < 3; ++b)
      worst_plane = std::max(worst_plane, std::abs(ct(map[a], map[b]) - ct2(a, b)) / C2.cwiseAbs().maxCoeff());
  }
  const double J = std::sqrt((1 + 2 * e2[0]) * (1 + 2 * e2[1]) - e2[2] * e2[2]);
  MESSAGE("3-D law against the plane-strain law: ", worst_plane, " (relative); S_33 ", s[2], " Pa, lambda ln J ",
          C(0, 1) * std::log(J), " Pa; W ", w, " and ", w2, " J/m^3");
  CHECK(worst_plane < 1e-13);
  CHECK(s[2] == doctest::Approx(C(0, 1) * std::log(J)).epsilon(1e-13));
  CHECK(w == doctest::Approx(w2).epsilon(1e-13));
  CHECK(std::abs(s[3]) + std::abs(s[4]) < 1e-13 * s.norm());

  // No admissible state when det C <= 0 (a stretch of 0 or less along x).
  e.setZero();
  e[0] = -0.5;
  CHECK_FALSE(fem::NeoHookeanLaw::evaluate(C, e, s, ct, w));
}

TEST_CASE_TEMPLATE("Hexahedra with the neo-Hookean law: internal force = dU/du and tangent = df/du at a large deformation",
                   E, NhHex, NhEas) {
  const fem::Block<S> blk{.size = V(0.02, 0.02, 0.06), .nx = 1, .ny = 1, .nz = 3};
  fem::Mesh<S> m = fem::make_block(blk);
  auto x = m.nodes();
  x.col(blk.node(1, 1, 1)) += V(0.002, -0.001, 0.003);  // distorted elements
  fem::Constraints<S> c;
  c.clamp(blk.face_nodes(fem::Face::z_lo));
  const fem::Structure<S, E> st(fem::Mesh<S>(x, m.elements()), Material{.E = 1e4, .nu = 0.45, .rho = 1100}, c);
  const Index n = st.num_dofs();
  // Bent, twisted and squeezed: 30 % sway, a quarter turn of twist, 25 % compression.
  VectorX u(n);
  for (Index k = 0; k < st.mesh().num_nodes(); ++k) {
    const V X = st.mesh().node(k);
    const double z = X.z() / 0.06, phi = 0.4 * z, cx = X.x() - 0.01, cy = X.y() - 0.01;
    u[3 * k] = 0.018 * z * z + (std::cos(phi) - 1) * cx - std::sin(phi) * cy + 0.0005 * std::sin(37.0 * k);
    u[3 * k + 1] = std::sin(phi) * cx + (std::cos(phi) - 1) * cy + 0.0005 * std::cos(11.0 * k);
    u[3 * k + 2] = -0.015 * z + 0.0005 * std::sin(5.0 * k);
  }
  for (const Index d : st.constraints().dofs()) u[d] = 0;
  const sphfem_test::Consistency fd = sphfem_test::consistency(st, u, 1e-8);
  CHECK(fd.force < 1e-6);
  CHECK(fd.tangent < 1e-6);
}

TEST_CASE_TEMPLATE("A neo-Hookean block squeezed to 40 % of its height: the exact homogeneous solution", E, NhHex,
                   NhEas) {
  // Unit cube, 2 x 2 x 2 elements, rollers on x = 0, y = 0, z = 0, its sides free.
  // Squeezed to stretch l it bulges to l_t with S_11 = S_22 = 0:
  //   μ (1 − 1/l_t²) + λ ln J / l_t² = 0,  J = l_t² l,
  // under the dead load P_33 = l S_33 per unit area, S_33 = μ (1 − 1/l²) + λ ln J / l².
  const double Y = 1e4, nu = 0.45, l = 0.4;
  const Material mat{.E = Y, .nu = nu, .rho = 1000};
  const double lam = Y * nu / ((1 + nu) * (1 - 2 * nu)), mu = Y / (2 * (1 + nu));
  double lt = 1;
  for (int it = 0; it < 50; ++it) {  // Newton on g(l_t) = μ (l_t² − 1) + λ ln(l_t² l)
    const double g = mu * (lt * lt - 1) + lam * std::log(lt * lt * l), dg = 2 * mu * lt + 2 * lam / lt;
    lt -= g / dg;
  }
  const double J = lt * lt * l, P33 = l * (mu * (1 - 1 / (l * l)) + lam * std::log(J) / (l * l));

  const fem::Block<S> blk{.size = V(1, 1, 1), .nx = 2, .ny = 2, .nz = 2};
  fem::Constraints<S> c;
  for (const Index k : blk.face_nodes(fem::Face::x_lo)) c.fix(k, 0, 0);
  for (const Index k : blk.face_nodes(fem::Face::y_lo)) c.fix(k, 1, 0);
  for (const Index k : blk.face_nodes(fem::Face::z_lo)) c.fix(k, 2, 0);
  const fem::Structure<S, E> st(fem::make_block(blk), mat, c);
  VectorX f = VectorX::Zero(st.num_dofs());
  for (Index j = 0; j <= blk.ny; ++j)
    for (Index i = 0; i <= blk.nx; ++i)  // a uniform traction: the trapezoid weights along i and j
      f[3 * blk.node(i, j, blk.nz) + 2] =
          P33 * (i == 0 || i == blk.nx ? 0.5 : 1.0) / double(blk.nx) * (j == 0 || j == blk.ny ? 0.5 : 1.0) / double(blk.ny);
  const VectorX u = st.solve_static(f, 12, {.force_tol = 1e-12});
  double worst_axial = 0, worst_side = 0;
  for (Index k = 0; k < st.mesh().num_nodes(); ++k) {
    const V X = st.mesh().node(k);
    worst_axial = std::max(worst_axial, std::abs(u[3 * k + 2] - (l - 1) * X.z()));
    worst_side = std::max(worst_side, std::abs(u[3 * k] - (lt - 1) * X.x()) + std::abs(u[3 * k + 1] - (lt - 1) * X.y()));
  }
  MESSAGE("dead load ", P33, " Pa for stretch ", l, ": top stretch ", 1 + u[3 * blk.node(2, 2, 2) + 2], ", lateral ",
          1 + u[3 * blk.node(2, 2, 2)], " (exact ", lt, "); largest nodal error ", worst_axial, " m axial, ", worst_side,
          " m lateral");
  CHECK(worst_axial < 1e-9);
  CHECK(worst_side < 1e-9);
  if constexpr (std::is_same_v<E, NhEas>) {
    // St Venant–Kirchhoff carries at most 0.19 E in uniaxial compression (at stretch
    // 1/√3): under this load it has no equilibrium.
    const fem::Structure<S, fem::Hex8Eas<S>> svk(fem::make_block(blk), mat, c);
    CHECK_THROWS_AS((void)svk.solve_static(f, 12), std::runtime_error);
  }
}

TEST_CASE("Hex8Eas with the neo-Hookean law: St Venant-Kirchhoff at small load; the elastica at PL^2/EI = 2 within 1 %") {
  const double L = 1, b = 0.02, t = 0.01, E = 12 / (b * t * t * t);  // EI = 1
  const fem::Block<S> blk{.origin = V(0, -b / 2, -t / 2), .size = V(L, b, t), .nx = 50, .ny = 1, .nz = 2};
  const Material mat{.E = E, .nu = 0, .rho = 1};
  const fem::Structure<S, fem::Hex8Eas<S>> svk(fem::make_block(blk), mat, clamp_root(blk));
  const fem::Structure<S, NhEas> nh(fem::make_block(blk), mat, clamp_root(blk));
  const std::vector<Index> tip = blk.face_nodes(fem::Face::x_hi);
  auto load = [&](double force) {
    VectorX f = VectorX::Zero(nh.num_dofs());
    for (Index k = 0; k <= blk.nz; ++k)
      for (Index j = 0; j <= blk.ny; ++j)
        f[3 * blk.node(blk.nx, j, k) + 2] = force * (j == 0 || j == blk.ny ? 0.5 : 1.0) / double(blk.ny) *
                                            (k == 0 || k == blk.nz ? 0.5 : 1.0) / double(blk.nz);
    return f;
  };
  auto mean = [&](const VectorX& u, int component) {
    double s = 0;
    for (const Index k : tip) s += u[3 * k + component];
    return s / double(tip.size());
  };
  const double small_svk = mean(svk.solve_static(load(-1e-4), 1), 2), small_nh = mean(nh.solve_static(load(-1e-4), 1), 2);
  MESSAGE("PL^2/EI = 1e-4: tip deflection St Venant-Kirchhoff ", small_svk, " m, neo-Hookean ", small_nh, " m");
  CHECK(small_nh == doctest::Approx(small_svk).epsilon(1e-6));

  const std::vector<std::array<double, 3>> ref = sphfem_test::elastica({2});  // k, u/L, v/L
  REQUIRE(ref.size() == 1);
  const auto [k, uref, vref] = ref[0];
  const VectorX u = nh.solve_static(load(-k), 6);
  const double uh = -mean(u, 0) / L, v = -mean(u, 2) / L;
  MESSAGE("PL^2/EI = ", k, ": v/L = ", v, " (elastica ", vref, ", ", (v / vref - 1) * 100, " %), u/L = ", uh, " (elastica ",
          uref, ", ", (uh / uref - 1) * 100, " %)");
  CHECK(std::abs(v / vref - 1) < 0.01);
  CHECK(std::abs(uh / uref - 1) < 0.01);
}
