// The neo-Hookean stress law (material.hpp) and Q4Eas with it: the tangent and
// the stress are the derivatives of the energy (finite differences), the law equals
// St Venant–Kirchhoff at small strain, it stiffens where St Venant–Kirchhoff
// collapses (confined compression), and the element's force and tangent are
// consistent with its energy at a large deformation.
#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include <sphfem/fem.hpp>

#include "consistency.hpp"

using S = sphfem::Space2d;
using sphfem::Index;
namespace fem = sphfem::fem;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using VectorX = Eigen::VectorXd;

namespace {

Mat3 plane_strain_C(double E, double nu) {
  return fem::StVenantKirchhoff<S>{.E = E, .nu = nu, .rho = 1}.voigt();
}

template <class Law>
double energy(const Mat3& C, const Vec3& e) {
  Vec3 s = Vec3::Zero();
  Mat3 ct = Mat3::Zero();
  double w = 0;
  REQUIRE(Law::evaluate(C, e, s, ct, w));
  return w;
}

}  // namespace

TEST_CASE("NeoHookeanLaw: S = dW/dE and Ct = dS/dE by central differences; at E = 0 Ct is the plane-strain C") {
  const Mat3 C = plane_strain_C(1e4, 0.45);
  const Vec3 e(-0.21, 0.13, 0.17);  // Voigt, engineering shear: a large strain
  Vec3 s = Vec3::Zero();
  Mat3 ct = Mat3::Zero();
  double w = 0;
  REQUIRE(fem::NeoHookeanLaw::evaluate(C, e, s, ct, w));
  const double h = 1e-6;
  for (int b = 0; b < 3; ++b) {
    Vec3 ep = e, em = e;
    ep[b] += h;
    em[b] -= h;
    // dW/dE_b equals S_b for the normal strains and S_12 for the engineering shear.
    const double dw = (energy<fem::NeoHookeanLaw>(C, ep) - energy<fem::NeoHookeanLaw>(C, em)) / (2 * h);
    CHECK(dw == doctest::Approx(s[b]).epsilon(1e-6));
    Vec3 sp = Vec3::Zero(), sm = Vec3::Zero();
    Mat3 tmp = Mat3::Zero();
    double wt = 0;
    fem::NeoHookeanLaw::evaluate(C, ep, sp, tmp, wt);
    fem::NeoHookeanLaw::evaluate(C, em, sm, tmp, wt);
    const Vec3 ds = (sp - sm) / (2 * h);
    for (int a = 0; a < 3; ++a) CHECK(ds[a] == doctest::Approx(ct(a, b)).epsilon(1e-6).scale(C.norm()));
  }
  REQUIRE(fem::NeoHookeanLaw::evaluate(C, Vec3(Vec3::Zero()), s, ct, w));
  CHECK((ct - C).norm() < 1e-12 * C.norm());
  CHECK(s.norm() < 1e-12 * C.norm());
  CHECK(w == 0.0);
  // Small strain: S − C E is second order in E, so its relative size falls tenfold per decade.
  auto rel = [&](double scale) {
    const Vec3 small = scale * Vec3(1, -0.4, 0.6);
    Vec3 sv = Vec3::Zero();
    Mat3 c2 = Mat3::Zero();
    double w2 = 0;
    REQUIRE(fem::NeoHookeanLaw::evaluate(C, small, sv, c2, w2));
    return (sv - C * small).norm() / (C * small).norm();
  };
  const double r3 = rel(1e-3), r4 = rel(1e-4);
  MESSAGE("|S - C E| / |C E|: ", r3, " at |E| ~ 1e-3, ", r4, " at 1e-4");
  CHECK(r3 < 1e-2);
  CHECK(r3 / r4 == doctest::Approx(10).epsilon(0.05));
  // No admissible state when det C <= 0.
  CHECK_FALSE(fem::NeoHookeanLaw::evaluate(C, Vec3(-0.5, 0.0, 0.0), s, ct, w));
}

TEST_CASE("Confined compression: St Venant-Kirchhoff's Cauchy stress collapses past stretch 1/sqrt(3), neo-Hookean's keeps growing") {
  const Mat3 C = plane_strain_C(1e4, 0.45);
  double last_nh = 0, peak_svk = 0, svk_at_02 = 0;
  for (double stretch = 0.98; stretch > 0.1; stretch -= 0.02) {
    const Vec3 e(0.5 * (stretch * stretch - 1), 0, 0);
    Vec3 s = Vec3::Zero();
    Mat3 ct = Mat3::Zero();
    double w = 0;
    REQUIRE(fem::NeoHookeanLaw::evaluate(C, e, s, ct, w));
    const double sigma_nh = stretch * s[0];  // Cauchy σ_11 = F S Fᵀ / J = s² S_11 / s
    CHECK(sigma_nh < last_nh);               // monotone: more compression, more pressure
    last_nh = sigma_nh;
    fem::SvkLaw::evaluate(C, e, s, ct, w);
    const double sigma_svk = stretch * s[0];
    peak_svk = std::min(peak_svk, sigma_svk);
    if (std::abs(stretch - 0.2) < 1e-9) svk_at_02 = sigma_svk;
  }
  MESSAGE("E = 1e4 Pa, nu = 0.45: St Venant-Kirchhoff resists at most ", -peak_svk, " Pa, ", -svk_at_02,
          " Pa at stretch 0.2; neo-Hookean ", -last_nh, " Pa at stretch 0.1");
  CHECK(-peak_svk < 0.75e4);        // the 0.73 E of docs/validation.md
  CHECK(-svk_at_02 < -0.5 * peak_svk);  // falling back
  CHECK(-last_nh > 10 * -peak_svk);     // the neo-Hookean element cannot be crushed flat
}

namespace {

using NhEas = fem::Q4Eas<S, fem::NeoHookeanLaw>;

fem::Structure<S, NhEas> block(fem::Plane plane = fem::Plane::strain) {
  fem::Rectangle<S> r{.width = 0.02, .height = 0.1, .nx = 2, .ny = 6};
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::bottom));
  return {fem::make_rectangle(r), {.E = 1e4, .nu = 0.45, .rho = 1100, .plane = plane}, c};
}

}  // namespace

TEST_CASE("Q4Eas with the neo-Hookean law: internal force = dU/du and tangent = df/du at a large deformation") {
  const auto st = block();
  const Index n = st.num_dofs();
  // A bent and squeezed plate: 30 % lateral sway at the top and 20 % vertical compression.
  VectorX u(n);
  for (Index k = 0; k < st.mesh().num_nodes(); ++k) {
    const auto X = st.mesh().node(k);
    const double y = X.y() / 0.1;
    u[2 * k] = 0.03 * y * y + 0.001 * std::sin(37.0 * k);
    u[2 * k + 1] = -0.02 * y + 0.001 * std::cos(11.0 * k);
  }
  for (Index d : st.constraints().dofs()) u[d] = 0;
  const sphfem_test::Consistency fd = sphfem_test::consistency(st, u, 1e-7);
  CHECK(fd.force < 1e-6);
  CHECK(fd.tangent < 1e-6);
}

TEST_CASE("Q4Eas with the neo-Hookean law equals St Venant-Kirchhoff at small load, and refuses plane stress") {
  const double L = 1, D = 0.1;
  fem::Rectangle<S> r{.origin = {0, -D / 2}, .width = L, .height = D, .nx = 20, .ny = 2};
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::left));
  const fem::StVenantKirchhoff<S> m{.E = 1e6, .nu = 0.3, .rho = 1};
  fem::Structure<S, fem::Q4Eas<S>> svk(fem::make_rectangle(r), m, c);
  fem::Structure<S, NhEas> nh(fem::make_rectangle(r), m, c);
  VectorX f = VectorX::Zero(svk.num_dofs());
  const Index tip = svk.mesh().nearest_node({L, 0});
  f[2 * tip + 1] = -1e-3;  // tip deflection ~ 5e-5 L: linear regime
  const double a = svk.solve_static(f)[2 * tip + 1], b = nh.solve_static(f)[2 * tip + 1];
  MESSAGE("tip deflection: St Venant-Kirchhoff ", a, ", neo-Hookean ", b);
  CHECK(b == doctest::Approx(a).epsilon(1e-5));
  CHECK_THROWS_WITH_AS((void)block(fem::Plane::stress), doctest::Contains("material.plane must be Plane::strain"),
                       std::invalid_argument);
}
