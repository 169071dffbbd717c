// One structure of several materials (Structure's material groups), a Rayleigh
// damping of its own per group, and an element formulation of its own per group
// (GroupElements): two disjoint cantilevers of different rubbers (or elements) in
// one structure must each behave exactly as when built alone (statics,
// frequencies, damped vibration, the element frequency bound), and bad groups are
// refused with the rule.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <sphfem/fem.hpp>
#include <sphfem/fem/stability.hpp>

using S = sphfem::Space2d;
using V = S::Vector;
using sphfem::Index;
namespace fem = sphfem::fem;
using VectorX = Eigen::VectorXd;
using Eas = fem::Q4Eas<S>;
using Q4 = fem::Q4<S>;
using NeoHookean = fem::Q4Eas<S, fem::NeoHookeanLaw>;
// Plain quads (kind 0), enhanced-strain quads (1), the neo-Hookean law (2).
using Per = fem::GroupElements<Q4, Eas, NeoHookean>;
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
template <class E = Eas>
fem::Structure<S, E> alone(const Material& m, bool nonlinear) {
  const fem::Rectangle<S> r = column(0);
  return {fem::make_rectangle(r), m, clamp_base(r, 0), {.nonlinear = nonlinear}};
}
// A's nodes first, then B's; elements likewise (group 0, then group 1); with
// `kinds`, group g of element formulation kinds[g].
template <class E = Eas>
fem::Structure<S, E> joined(bool nonlinear, std::vector<int> kinds = {}) {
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
  return {fem::Mesh<S>(std::move(x), std::move(quads)), {kA, kB}, group, c,
          {.nonlinear = nonlinear, .group_element = std::move(kinds)}};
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

// What `f` throws as std::invalid_argument, or "no exception".
template <class F>
std::string message(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return std::string(e.what());
  }
  return std::string("no exception");
}

// A damped lightly by mass and B strongly by stiffness, joined (one Rayleigh pair
// per group) and each alone, integrated by `I`: tip loads held 20 ms, then
// released, 0.2 s at dt = 2e-4 s. The joint run must follow each plate alone
// within `tol` of its peak and dissipate what the two dissipate alone (relative
// `energy_tol`).
template <class I, class EJ, class EA, class EB>
void damped_pair(const std::string& what, fem::Structure<S, EJ> joint_structure, fem::Structure<S, EA> a_structure,
                 fem::Structure<S, EB> b_structure, double tol, double energy_tol) {
  const fem::RayleighCoefficients ca{.alpha0 = 4.0, .alpha1 = 0.0}, cb{.alpha0 = 0.0, .alpha1 = 2e-4};
  const Index na = (kNx + 1) * (kNy + 1);
  fem::Solver<S, EJ, I, fem::Rayleigh> joint(std::move(joint_structure), {}, fem::Rayleigh{.groups = {ca, cb}});
  fem::Solver<S, EA, I, fem::Rayleigh> a(std::move(a_structure), {}, fem::Rayleigh{.alpha0 = ca.alpha0, .alpha1 = ca.alpha1});
  fem::Solver<S, EB, I, fem::Rayleigh> b(std::move(b_structure), {}, fem::Rayleigh{.alpha0 = cb.alpha0, .alpha1 = cb.alpha1});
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
  MESSAGE(what, ": 0.2 s, largest joint-minus-alone displacement A ", worst_a / peak_a, ", B ", worst_b / peak_b,
          " of the peak; dissipated joint ", ej.dissipated, " J, alone ", ea.dissipated + eb.dissipated, " J");
  CHECK(worst_a <= tol * peak_a);
  CHECK(worst_b <= tol * peak_b);
  REQUIRE(ea.dissipated > 0);
  REQUIRE(eb.dissipated > 0);
  CHECK(ej.dissipated == doctest::Approx(ea.dissipated + eb.dissipated).epsilon(energy_tol));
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
  // Newton stops at its tolerance on the joint residual in the nonlinear runs.
  for (const bool nonlinear : {false, true})
    damped_pair<fem::Newmark>(nonlinear ? "Newmark, nonlinear" : "Newmark, linear", joined(nonlinear), alone(kA, nonlinear),
                              alone(kB, nonlinear), nonlinear ? 1e-6 : 1e-9, nonlinear ? 1e-5 : 1e-9);
}

TEST_CASE("Materials: bad groups are refused with the rule") {
  const fem::Mesh<S> m = fem::make_rectangle(column(0));
  const fem::Constraints<S> c = clamp_base(column(0), 0);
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

TEST_CASE("Elements per group: an enhanced-strain plate beside a plain-quad plate deflects as each does alone (static, nonlinear)") {
  // A of Q4-EAS (kind 1), B of plain Q4 (kind 0), which locks in bending.
  const fem::Structure<S, Per> st = joined<Per>(true, {1, 0});
  REQUIRE(st.element_kind(0) == 1);
  REQUIRE(st.element_kind(st.mesh().num_elements() - 1) == 0);
  const Index na = (kNx + 1) * (kNy + 1);
  const fem::Structure<S, Eas> a = alone<Eas>(kA, true);
  const fem::Structure<S, Q4> b = alone<Q4>(kB, true);
  const VectorX fj = tip_load(st.num_dofs(), 0, 25.0) + tip_load(st.num_dofs(), na, 35.0);
  const VectorX u = st.solve_static(fj, 8);
  const VectorX ua = a.solve_static(tip_load(a.num_dofs(), 0, 25.0), 8), ub = b.solve_static(tip_load(b.num_dofs(), 0, 35.0), 8);
  const double tip_a = ua[2 * (na - 1)], tip_b = ub[2 * (na - 1)];
  // The same plate B in enhanced-strain quads: how much the plain quad locks.
  const VectorX ub_eas = alone<Eas>(kB, true).solve_static(tip_load(a.num_dofs(), 0, 35.0), 8);
  MESSAGE("tip deflections alone: A (Q4-EAS) ", tip_a * 1e3, " mm, B (Q4) ", tip_b * 1e3, " mm (", ub_eas[2 * (na - 1)] * 1e3,
          " mm in Q4-EAS); joint minus alone: A ", max_diff(u, 0, ua), " m, B ", max_diff(u, na, ub), " m");
  REQUIRE(tip_b < 0.9 * ub_eas[2 * (na - 1)]);  // the formulations differ
  CHECK(max_diff(u, 0, ua) <= 1e-9 * tip_a);
  CHECK(max_diff(u, na, ub) <= 1e-9 * tip_b);
  CHECK(st.strain_energy(u) == doctest::Approx(a.strain_energy(ua) + b.strain_energy(ub)).epsilon(1e-9));
  // Stresses come from each element's own formulation.
  const Index e_b = st.mesh().num_elements() - 1;
  const double s_joint = st.stress(u, e_b, 3)[1], s_alone = b.stress(ub, b.mesh().num_elements() - 1, 3)[1];
  CHECK(s_joint == doctest::Approx(s_alone).epsilon(1e-9));
}

TEST_CASE("Elements per group: frequencies and the element frequency bound are those of the plates alone") {
  const fem::Structure<S, Per> st = joined<Per>(false, {1, 0});
  const fem::Structure<S, Eas> a = alone<Eas>(kA, false);
  const fem::Structure<S, Q4> b = alone<Q4>(kB, false);
  const VectorX wa = a.natural_frequencies(4), wb = b.natural_frequencies(4);
  std::vector<double> both(wa.data(), wa.data() + 4);
  both.insert(both.end(), wb.data(), wb.data() + 4);
  std::sort(both.begin(), both.end());
  const VectorX w = st.natural_frequencies(4);
  for (int k = 0; k < 4; ++k) {
    MESSAGE("mode ", k + 1, ": ", w[k] / (2 * M_PI), " Hz, plates alone ", both[static_cast<std::size_t>(k)] / (2 * M_PI), " Hz");
    CHECK(w[k] == doctest::Approx(both[static_cast<std::size_t>(k)]).epsilon(1e-8));
  }
  // The element-by-element bound takes each element's own formulation: the
  // joint bound is the larger of the two plates' bounds (B sits 0.1 m to the
  // side, so its geometry differs by round-off).
  const double bj = fem::element_frequency_bound(st).omega;
  const double ba = fem::element_frequency_bound(a).omega, bb = fem::element_frequency_bound(b).omega;
  MESSAGE("element bounds: joint ", bj, " rad/s, A ", ba, ", B ", bb);
  CHECK(bj == doctest::Approx(std::max(ba, bb)).epsilon(1e-12));
}

TEST_CASE("Elements per group: a damped vibration with Wilson-theta follows each plate alone") {
  damped_pair<fem::WilsonTheta>("Wilson-theta, Q4-EAS beside Q4", joined<Per>(true, {1, 0}), alone<Eas>(kA, true),
                                alone<Q4>(kB, true), 1e-6, 1e-5);
}

TEST_CASE("Elements per group: bad formulation choices are refused with the rule") {
  CHECK(message([&] { (void)joined<Per>(true, {1}); }) ==
        "sphfem::fem::Structure: options.group_element size must equal the material count 2 (or be empty) (got 1)");
  CHECK(message([&] { (void)joined<Per>(true, {1, 3}); }) ==
        "sphfem::fem::Structure: options.group_element[1] must be in [0, 3) (the element policy's formulations) (got 3)");
  CHECK(message([&] { (void)joined<Eas>(true, {0, 1}); }) ==
        "sphfem::fem::Structure: options.group_element[1] must be in [0, 1) (the element policy's formulations) (got 1)");
  // The neo-Hookean formulation reads a plane-strain material; A and B are plane strain by default.
  Material stress = kB;
  stress.plane = fem::Plane::stress;
  const fem::Mesh<S> m = fem::make_rectangle(column(0));
  const std::vector<Index> ones(static_cast<std::size_t>(m.num_elements()), 1);
  CHECK(message([&] { fem::Structure<S, Per>(m, {kA, stress}, ones, clamp_base(column(0), 0), {.group_element = {1, 2}}); }) ==
        "sphfem::fem::Structure: materials[1].plane must be Plane::strain for this element's stress law (it reads Lamé's λ, "
        "μ from the plane-strain C) (got 1)");
  CHECK(message([&] { (void)fem::Structure<S, Per>(m, {kA, stress}, ones, clamp_base(column(0), 0), {.group_element = {2, 1}}); }) ==
        "no exception");
  CHECK(message([&] { (void)Per::prepare(Per::NodeBlock::Zero(), kA.voigt(), 1.0, -1); }) ==
        "sphfem::fem::GroupElements: kind must be in [0, 3) (got -1)");
}
