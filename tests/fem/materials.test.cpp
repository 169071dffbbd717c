// One structure of several materials (Structure's material groups) and a Rayleigh
// damping of its own per group: two disjoint cantilevers of different rubbers in one
// structure must each behave exactly as when built alone (statics, frequencies,
// damped vibration), and bad groups are refused with the rule.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <sphfem/fem.hpp>

using S = sphfem::Space2d;
using V = S::Vector;
using sphfem::Index;
namespace fem = sphfem::fem;
using VectorX = Eigen::VectorXd;
using Eas = fem::Q4Eas<S>;
using Material = fem::StVenantKirchhoff<S>;

namespace {

// Two vertical cantilevers, 10 x 100 mm, clamped at their bases: A of a soft rubber
// at x = 0, B three times stiffer and denser at x = 0.1 m.
const Material kA{.E = 5e6, .nu = 0.45, .rho = 1300};
const Material kB{.E = 1.5e7, .nu = 0.4, .rho = 1800};
constexpr Index kNx = 2, kNy = 12;

fem::Rectangle<S> column(double x0) {
  return {.origin = V(x0, 0), .width = 0.01, .height = 0.1, .nx = kNx, .ny = kNy};
}
fem::Constraints<S> clamp_base(const fem::Rectangle<S>& r, Index offset) {
  fem::Constraints<S> c;
  std::vector<Index> base = r.edge_nodes(fem::Edge::bottom);
  for (Index& n : base) n += offset;
  c.clamp(base);
  return c;
}
fem::Structure<S, Eas> alone(const Material& m, bool nonlinear) {
  const fem::Rectangle<S> r = column(0);
  return {fem::make_rectangle(r), m, clamp_base(r, 0), {.nonlinear = nonlinear}};
}
// A's nodes first, then B's; elements likewise (group 0, then group 1).
fem::Structure<S, Eas> joined(bool nonlinear) {
  const fem::Mesh<S> a = fem::make_rectangle(column(0)), b = fem::make_rectangle(column(0.1));
  const Index na = a.num_nodes();
  typename fem::Mesh<S>::NodeMatrix x(2, na + b.num_nodes());
  x << a.nodes(), b.nodes();
  std::vector<typename fem::Mesh<S>::Quad> quads;
  std::vector<Index> group;
  for (Index e = 0; e < a.num_elements(); ++e) quads.push_back(a.element(e)), group.push_back(0);
  for (Index e = 0; e < b.num_elements(); ++e) {
    auto q = b.element(e);
    for (auto& n : q) n += na;
    quads.push_back(q), group.push_back(1);
  }
  fem::Constraints<S> c;
  for (const Index n : column(0).edge_nodes(fem::Edge::bottom)) c.clamp(n).clamp(n + na);
  return {fem::Mesh<S>(std::move(x), std::move(quads)), {kA, kB}, group, c, {.nonlinear = nonlinear}};
}
// Full load of a horizontal force F at the top-right node of the column starting at node `offset`.
VectorX tip_load(Index dofs, Index offset, double F) {
  VectorX f = VectorX::Zero(dofs);
  f[2 * (offset + (kNx + 1) * (kNy + 1) - 1)] = F;
  return f;
}
double max_diff(const VectorX& joint, Index offset, const VectorX& single) {
  return (joint.segment(2 * offset, single.size()) - single).cwiseAbs().maxCoeff();
}

}  // namespace

TEST_CASE("Materials: each plate of a two-material structure deflects under load as it does alone (static, nonlinear)") {
  const fem::Structure<S, Eas> st = joined(true);
  REQUIRE(st.num_groups() == 2);
  const Index na = (kNx + 1) * (kNy + 1);
  const fem::Structure<S, Eas> a = alone(kA, true), b = alone(kB, true);
  // Loads that bend A's tip through about 15 % of its length, B's through half that.
  const VectorX fj = tip_load(st.num_dofs(), 0, 25.0) + tip_load(st.num_dofs(), na, 35.0);
  const VectorX u = st.solve_static(fj, 8);
  const VectorX ua = a.solve_static(tip_load(a.num_dofs(), 0, 25.0), 8), ub = b.solve_static(tip_load(b.num_dofs(), 0, 35.0), 8);
  const double tip_a = ua[2 * (na - 1)], tip_b = ub[2 * (na - 1)];
  MESSAGE("tip deflections alone: A ", tip_a * 1e3, " mm, B ", tip_b * 1e3, " mm; joint minus alone: A ",
          max_diff(u, 0, ua), " m, B ", max_diff(u, na, ub), " m");
  REQUIRE(tip_a > 0.005);
  REQUIRE(std::abs(tip_a - tip_b) > 0.1 * tip_a);  // the materials differ
  CHECK(max_diff(u, 0, ua) <= 1e-9 * tip_a);
  CHECK(max_diff(u, na, ub) <= 1e-9 * tip_b);
  // The strain energy is the sum of the two.
  CHECK(st.strain_energy(u) == doctest::Approx(a.strain_energy(ua) + b.strain_energy(ub)).epsilon(1e-9));
  // Gravity loads each column with its own density.
  const VectorX g = st.body_force(V(0, -9.81));
  CHECK(g.head(2 * na).sum() == doctest::Approx(-9.81 * kA.rho * 0.001).epsilon(1e-12));
  CHECK(g.tail(2 * na).sum() == doctest::Approx(-9.81 * kB.rho * 0.001).epsilon(1e-12));
}

TEST_CASE("Materials: the natural frequencies of a two-material structure are those of its plates") {
  const fem::Structure<S, Eas> st = joined(false);
  const VectorX wa = alone(kA, false).natural_frequencies(4), wb = alone(kB, false).natural_frequencies(4);
  std::vector<double> both(wa.data(), wa.data() + 4);
  both.insert(both.end(), wb.data(), wb.data() + 4);
  std::sort(both.begin(), both.end());
  const VectorX w = st.natural_frequencies(4);
  for (int k = 0; k < 4; ++k) {
    MESSAGE("mode ", k + 1, ": ", w[k] / (2 * M_PI), " Hz, plates alone ", both[static_cast<std::size_t>(k)] / (2 * M_PI), " Hz");
    CHECK(w[k] == doctest::Approx(both[static_cast<std::size_t>(k)]).epsilon(1e-8));
  }
}

TEST_CASE("Materials: a Rayleigh damping per material group damps each plate as its own damping does alone") {
  // A damped lightly by mass, B strongly by stiffness; a tip load held 20 ms, then released.
  const fem::RayleighCoefficients ca{.alpha0 = 4.0, .alpha1 = 0.0}, cb{.alpha0 = 0.0, .alpha1 = 2e-4};
  const Index na = (kNx + 1) * (kNy + 1);
  for (const bool nonlinear : {false, true}) {
    fem::Solver<S, Eas, fem::Newmark, fem::Rayleigh> joint(joined(nonlinear), {}, fem::Rayleigh{.groups = {ca, cb}});
    fem::Solver<S, Eas, fem::Newmark, fem::Rayleigh> a(alone(kA, nonlinear), {}, fem::Rayleigh{.alpha0 = ca.alpha0, .alpha1 = ca.alpha1});
    fem::Solver<S, Eas, fem::Newmark, fem::Rayleigh> b(alone(kB, nonlinear), {}, fem::Rayleigh{.alpha0 = cb.alpha0, .alpha1 = cb.alpha1});
    const double dt = 2e-4;
    double worst_a = 0, worst_b = 0, peak_a = 0, peak_b = 0;
    for (int n = 0; n < 1000; ++n) {
      const double on = n < 100 ? 1.0 : 0.0;
      joint.step(dt, VectorX(tip_load(joint.num_dofs(), 0, 0.3 * on) + tip_load(joint.num_dofs(), na, 0.9 * on)));
      a.step(dt, tip_load(a.num_dofs(), 0, 0.3 * on));
      b.step(dt, tip_load(b.num_dofs(), 0, 0.9 * on));
      worst_a = std::max(worst_a, max_diff(joint.displacement(), 0, a.displacement()));
      worst_b = std::max(worst_b, max_diff(joint.displacement(), na, b.displacement()));
      peak_a = std::max(peak_a, a.displacement().cwiseAbs().maxCoeff());
      peak_b = std::max(peak_b, b.displacement().cwiseAbs().maxCoeff());
    }
    const fem::Energy ej = joint.energy(), ea = a.energy(), eb = b.energy();
    MESSAGE(std::string(nonlinear ? "nonlinear" : "linear"), ": 0.2 s, largest joint-minus-alone displacement A ", worst_a / peak_a,
            ", B ", worst_b / peak_b, " of the peak; dissipated joint ", ej.dissipated, " J, alone ", ea.dissipated + eb.dissipated, " J");
    // Newton stops at its tolerance on the joint residual in the nonlinear runs.
    const double tol = nonlinear ? 1e-6 : 1e-9;
    CHECK(worst_a <= tol * peak_a);
    CHECK(worst_b <= tol * peak_b);
    REQUIRE(ea.dissipated > 0);
    REQUIRE(eb.dissipated > 0);
    CHECK(ej.dissipated == doctest::Approx(ea.dissipated + eb.dissipated).epsilon(nonlinear ? 1e-5 : 1e-9));
  }
}

TEST_CASE("Materials: bad groups are refused with the rule") {
  const fem::Mesh<S> m = fem::make_rectangle(column(0));
  const fem::Constraints<S> c = clamp_base(column(0), 0);
  auto message = [&](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  const std::vector<Index> two(static_cast<std::size_t>(m.num_elements()), 1);
  CHECK(message([&] { fem::Structure<S, Eas>(m, std::vector<Material>{}, {}, c); }) ==
        "sphfem::fem::Structure: materials must hold at least one material (got 0)");
  CHECK(message([&] { fem::Structure<S, Eas>(m, {kA}, two, c); }) == "sphfem::fem::Structure: element_group[0] must be in [0, 1) (got 1)");
  CHECK(message([&] { fem::Structure<S, Eas>(m, {kA, kB}, {0, 1}, c); }) ==
        "sphfem::fem::Structure: element_group size must equal the element count 24 (got 2)");
  Material thick = kB;
  thick.thickness = 2;
  CHECK(message([&] { fem::Structure<S, Eas>(m, {kA, thick}, two, c); }) ==
        "sphfem::fem::Structure: materials[1].thickness must equal materials[0].thickness = 1 (got 2)");
  CHECK(message([&] { fem::Solver<S, Eas, fem::Newmark, fem::Rayleigh>(alone(kA, true), {}, fem::Rayleigh{.groups = {{}, {}}}); }) ==
        "sphfem::fem::Solver: damping groups must hold one pair per material group (1) (got 2)");
  CHECK(message([&] { fem::Solver<S, Eas, fem::Newmark, fem::Rayleigh>(joined(true), {}, fem::Rayleigh{.groups = {{}, {.alpha0 = -1}}}); }) ==
        "sphfem::fem::Rayleigh: groups[1].alpha0 must be finite and >= 0 (got -1)");
}
