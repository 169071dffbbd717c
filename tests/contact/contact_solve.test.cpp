#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <sphfem/contact/contact_mechanics.hpp>
#include <sphfem/contact/contact_solve.hpp>
#include <sphfem/contact/coupled.hpp>

namespace {
using S = sphfem::Space2d;
using sphfem::Index;
using Vec = S::Vector;
using VecX = Eigen::VectorXd;
namespace ct = sphfem::contact;

// A mock structure: du = C df with a fixed symmetric positive semi-definite C.
struct MatrixCompliance {
  Eigen::MatrixXd C;
  VecX operator()(const VecX& f) const { return C * f; }
};

// Contact of particle `p` on the segment node 0 -> node 1 at xi, normal +y, gap g.
ct::Contact<S> contact(Index p, double xi, double g, Index a = 0, Index b = 1) {
  ct::Contact<S> c;
  c.particle = p;
  c.node_a = a;
  c.node_b = b;
  c.xi = xi;
  c.normal = Vec(0, 1);
  c.gap = g;
  return c;
}

// The gaps after a solve recomputed from the mock's C, not from the solver:
// the particle moves Δt²λ/(2m) along n, the segment's nodes by du = C f with
// f = −λ n shared (1 − ξ, ξ) over its two nodes, so
// g' = g₀ + Δt²λ/(2m) − n·((1 − ξ) du_a + ξ du_b).
std::vector<double> gaps_by_hand(const std::vector<ct::Contact<S>>& cs, const std::vector<double>& lambda,
                                 const VecX& mass, const Eigen::MatrixXd& C, double dt, VecX* nodal = nullptr) {
  VecX f = VecX::Zero(C.rows());
  for (std::size_t k = 0; k < cs.size(); ++k) {
    f.segment<2>(2 * cs[k].node_a) -= (1 - cs[k].xi) * lambda[k] * cs[k].normal;
    f.segment<2>(2 * cs[k].node_b) -= cs[k].xi * lambda[k] * cs[k].normal;
  }
  const VecX du = C * f;
  std::vector<double> g(cs.size());
  for (std::size_t k = 0; k < cs.size(); ++k) {
    const Vec du_c = (1 - cs[k].xi) * du.segment<2>(2 * cs[k].node_a) + cs[k].xi * du.segment<2>(2 * cs[k].node_b);
    g[k] = cs[k].gap + dt * dt * lambda[k] / (2 * mass[cs[k].particle]) - cs[k].normal.dot(du_c);
  }
  if (nodal) *nodal = f;
  return g;
}

// Random contacts on the segments of a 40-node chain with a random SPD compliance (1e-7 m/N scale).
struct RandomProblem {
  MatrixCompliance mock;
  VecX mass;
  std::vector<ct::Contact<S>> contacts;
  Index n_dofs = 0;
};
RandomProblem random_problem(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  RandomProblem r;
  const Index n_nodes = 40;
  r.n_dofs = 2 * n_nodes;
  Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(r.n_dofs, r.n_dofs, [&] { return u(rng); });
  r.mock.C = 1e-7 * (A * A.transpose() / double(r.n_dofs) + Eigen::MatrixXd::Identity(r.n_dofs, r.n_dofs));
  const Index n_particles = 300;
  r.mass.resize(n_particles);
  for (Index p = 0; p < n_particles; ++p) {
    r.mass[p] = 0.01 * (1.5 + u(rng));
    if (p % 2) continue;
    const Index a = std::uniform_int_distribution<Index>(0, n_nodes - 2)(rng);
    ct::Contact<S> c = contact(p, 0.5 + 0.5 * u(rng), 1e-4 * u(rng), a, a + 1);
    const double phi = 0.3 * u(rng);
    c.normal = Vec(std::sin(phi), std::cos(phi));
    r.contacts.push_back(c);
  }
  return r;
}

template <class F>
std::string message(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}
}  // namespace

TEST_CASE("A particle pressed into a spring-supported segment gets the analytic force and closes the gap") {
  // Both nodes of the segment rest on vertical springs of stiffness k: compliance 1/k on the y dofs.
  const double k = 2.0e4, m = 0.01, dt = 1e-3, xi = 0.3, g0 = -1e-4;
  MatrixCompliance mock{Eigen::MatrixXd::Zero(4, 4)};
  mock.C(1, 1) = mock.C(3, 3) = 1 / k;
  ct::ComplianceColumns<double, MatrixCompliance> cols(mock, 4);
  const std::vector<ct::Contact<S>> cs{contact(0, xi, g0)};
  VecX mass = VecX::Constant(1, m);
  const auto sol = ct::solve_contacts<S>(cs, mass, cols, {.dt = dt});
  // g0 + λ (Δt²/(2m) + ((1-ξ)² + ξ²)/k) = 0
  const double lambda = -g0 / (dt * dt / (2 * m) + ((1 - xi) * (1 - xi) + xi * xi) / k);
  CHECK(sol.converged);
  CHECK(sol.lambda[0] == doctest::Approx(lambda).epsilon(1e-12));
  CHECK(std::abs(sol.gap[0]) < 1e-15);
  CHECK(sol.acceleration.col(0).isApprox(Vec(0, lambda / m)));
  CHECK(sol.nodal_force[1] == doctest::Approx(-(1 - xi) * lambda));
  CHECK(sol.nodal_force[3] == doctest::Approx(-xi * lambda));
  // The springs really move by f/k, and the particle by Δt²/(2m) λ: the gap closes.
  const double du_a = sol.nodal_force[1] / k, du_b = sol.nodal_force[3] / k;
  const double dx_p = dt * dt / (2 * m) * lambda;
  CHECK(g0 + dx_p - (1 - xi) * du_a - xi * du_b == doctest::Approx(0).scale(1e-4).epsilon(1e-10));
  // One contact, two involved dofs: the force form asks for one response (to the
  // contact's load); the displacement form for one column per involved dof.
  CHECK(cols.calls() == 1);
  ct::ComplianceColumns<double, MatrixCompliance> cols_y(mock, 4);
  const auto sol_y = ct::solve_contacts<S>(cs, mass, cols_y, {.dt = dt, .form = ct::SolveForm::displacement});
  CHECK(cols_y.calls() == 2);
  CHECK(sol_y.lambda[0] == doctest::Approx(lambda).epsilon(1e-12));
}

TEST_CASE("A rigid segment pushes the particle exactly to zero gap") {
  const double m = 0.004, dt = 2e-5, g0 = -3e-4;
  MatrixCompliance rigid{Eigen::MatrixXd::Zero(4, 4)};
  ct::ComplianceColumns<double, MatrixCompliance> cols(rigid, 4);
  const std::vector<ct::Contact<S>> cs{contact(3, 0.5, g0)};
  VecX mass = VecX::Constant(5, m);
  const auto sol = ct::solve_contacts<S>(cs, mass, cols, {.dt = dt});
  CHECK(sol.lambda[0] == doctest::Approx(-g0 * 2 * m / (dt * dt)).epsilon(1e-13));
  // Δx = Δt²/2 · a moves the particle by -g0 along n.
  CHECK(dt * dt / 2 * sol.acceleration(1, 0) == doctest::Approx(-g0).epsilon(1e-13));
  CHECK(std::abs(sol.gap[0]) < 1e-18);
}

TEST_CASE("A tensile contact is dropped and a newly violated one is added") {
  const double m = 0.01, dt = 1e-3;
  // Node 0 and node 1 on soft springs (1/k = 1e-3 m/N).
  MatrixCompliance soft{Eigen::MatrixXd::Zero(4, 4)};
  soft.C(1, 1) = soft.C(3, 3) = 1e-3;
  SUBCASE("tensile") {
    // Particle 0 deep in near node 0 pushes the segment away; particle 1 just touching
    // near node 0 would need a pull to stay at zero gap.
    ct::ComplianceColumns<double, MatrixCompliance> cols(soft, 4);
    const std::vector<ct::Contact<S>> cs{contact(0, 0.1, -1e-3), contact(1, 0.15, -1e-6)};
    VecX mass = VecX::Constant(2, m);
    const auto sol = ct::solve_contacts<S>(cs, mass, cols, {.dt = dt});
    CHECK(sol.converged);
    CHECK(sol.lambda[0] > 0);
    CHECK(sol.lambda[1] == 0.0);
    CHECK(sol.gap[1] > 0);
    CHECK(std::abs(sol.gap[0]) < 1e-15);
    CHECK(sol.n_active == 1);
  }
  SUBCASE("newly violated") {
    // A lever: pushing node 0 down lifts node 1 (negative coupling, C still positive definite).
    MatrixCompliance lever = soft;
    lever.C(1, 3) = lever.C(3, 1) = -0.9e-3;
    ct::ComplianceColumns<double, MatrixCompliance> cols(lever, 4);
    const std::vector<ct::Contact<S>> cs{contact(0, 0.0, -1e-3), contact(1, 1.0, 1e-5)};
    VecX mass = VecX::Constant(2, m);
    const auto sol = ct::solve_contacts<S>(cs, mass, cols, {.dt = dt});
    CHECK(sol.converged);
    CHECK(sol.iterations >= 2);
    CHECK(sol.lambda[0] > 0);
    CHECK(sol.lambda[1] > 0);
    CHECK(std::abs(sol.gap[0]) < 1e-15);
    CHECK(std::abs(sol.gap[1]) < 1e-15);
  }
}

TEST_CASE("Action equals reaction and complementarity holds for many random contacts") {
  const RandomProblem problem = random_problem(7);
  const MatrixCompliance& mock = problem.mock;
  const Index n_nodes = problem.n_dofs / 2, n_dofs = problem.n_dofs;
  ct::ComplianceColumns<double, MatrixCompliance> cols(mock, n_dofs);
  const std::vector<ct::Contact<S>>& cs = problem.contacts;
  const VecX& mass = problem.mass;
  const auto sol = ct::solve_contacts<S>(cs, mass, cols, {.dt = 2e-4, .gap_tolerance = 1e-14});
  CHECK(sol.converged);
  CHECK(sol.n_active > 0);
  CHECK(sol.n_active < static_cast<Index>(cs.size()));
  double scale = 0;
  for (std::size_t k = 0; k < cs.size(); ++k) {
    CHECK(sol.lambda[k] >= 0);
    CHECK(sol.gap[k] > -1e-13);
    if (sol.lambda[k] > 0) CHECK(std::abs(sol.gap[k]) < 1e-13);
    scale = std::max(scale, sol.lambda[k]);
  }
  Vec nodal = Vec::Zero();
  for (Index n = 0; n < n_nodes; ++n) nodal += sol.nodal_force.segment<2>(2 * n);
  CHECK((sol.force_on_fluid + nodal).norm() < 1e-13 * scale * double(cs.size()));
  CHECK((sol.force_on_fluid + sol.force_on_structure).norm() < 1e-13 * scale * double(cs.size()));
  Vec particles = Vec::Zero();
  for (std::size_t k = 0; k < cs.size(); ++k) particles += mass[cs[k].particle] * sol.acceleration.col(static_cast<Index>(k));
  CHECK((particles - sol.force_on_fluid).norm() < 1e-12 * scale);
  // Only the involved dofs were asked for, never the whole structure.
  CHECK(cols.calls() <= n_dofs);

  // Complementarity on gaps recomputed from the mock's C (not the solver's gaps),
  // and the nodal forces against W λ assembled by hand.
  VecX f_hand;
  const std::vector<double> g = gaps_by_hand(cs, sol.lambda, mass, mock.C, 2e-4, &f_hand);
  double worst_gap = 0, worst_product = 0, lambda_max = 0;
  for (std::size_t k = 0; k < cs.size(); ++k) {
    worst_gap = std::min(worst_gap, g[k]);
    worst_product = std::max(worst_product, std::abs(sol.lambda[k] * g[k]));
    lambda_max = std::max(lambda_max, sol.lambda[k]);
    if (sol.lambda[k] > 0) CHECK(std::abs(g[k]) < 1e-18);
    else CHECK(std::abs(g[k] - sol.gap[k]) < 1e-18);
  }
  MESSAGE("hand-recomputed gaps: most negative ", worst_gap, " m, max |λ g| ", worst_product, " N m (λ up to ",
          lambda_max, " N)");
  // Round-off on gaps of 1e-4 m: reached 1.8e-20 m.
  CHECK(worst_gap > -1e-18);
  CHECK((f_hand - sol.nodal_force).cwiseAbs().maxCoeff() < 1e-13 * lambda_max);
}

TEST_CASE("The Gauss-Seidel fallback (forced by max_iterations = 1) reaches the active set's answer") {
  const RandomProblem p = random_problem(7);
  const double dt = 2e-4;
  ct::ComplianceColumns<double, MatrixCompliance> cols_as(p.mock, p.n_dofs), cols_fb(p.mock, p.n_dofs);
  const auto as = ct::solve_contacts<S>(p.contacts, p.mass, cols_as, {.dt = dt, .gap_tolerance = 1e-14});
  const auto fb = ct::solve_contacts<S>(p.contacts, p.mass, cols_fb, {.dt = dt, .max_iterations = 1, .gap_tolerance = 1e-14});
  REQUIRE(as.converged);
  CHECK_FALSE(as.fallback);
  CHECK(as.iterations > 1);  // one active-set iteration is not enough here: the fallback really runs
  CHECK(fb.fallback);
  CHECK(fb.converged);
  double lambda_max = 0, dl = 0;
  for (std::size_t k = 0; k < p.contacts.size(); ++k) {
    lambda_max = std::max(lambda_max, as.lambda[k]);
    dl = std::max(dl, std::abs(fb.lambda[k] - as.lambda[k]));
  }
  const std::vector<double> g = gaps_by_hand(p.contacts, fb.lambda, p.mass, p.mock.C, dt);
  double worst_gap = 0, worst_product = 0;
  for (std::size_t k = 0; k < p.contacts.size(); ++k) {
    worst_gap = std::min(worst_gap, g[k]);
    worst_product = std::max(worst_product, std::abs(fb.lambda[k] * g[k]));
  }
  MESSAGE("fallback after ", fb.iterations, " iterations: max |λ_fb − λ_as| = ", dl / lambda_max,
          " of λ_max; hand-recomputed gaps >= ", worst_gap, " m, max |λ g| = ", worst_product);
  // Reached: |Δλ| = 5.2e-12 λ_max after 7 sweeps, gaps >= -4.8e-17 m; bounds about 5x.
  CHECK(fb.n_active == as.n_active);
  CHECK(dl < 2.5e-11 * lambda_max);
  CHECK(worst_gap > -2.5e-16);
  CHECK((fb.nodal_force - as.nodal_force).cwiseAbs().maxCoeff() < 2.5e-11 * lambda_max);
}

TEST_CASE("SolveParams, ContactParams and CoupledParams refuse each out-of-range value, naming parameter, rule and value") {
  using SP = ct::SolveParams<double>;
  CHECK(message([] { SP{.dt = 0}.validate(); }) == "sphfem::contact::SolveParams: dt must be finite and > 0 (got 0)");
  CHECK(message([] { SP{.dt = 1, .max_iterations = 0}.validate(); }) ==
        "sphfem::contact::SolveParams: max_iterations must be >= 1 (got 0)");
  CHECK(message([] { SP{.dt = 1, .gap_tolerance = -1e-9}.validate(); }) ==
        "sphfem::contact::SolveParams: gap_tolerance must be finite and >= 0 (got -1e-09)");
  CHECK(message([] { SP{.dt = 1}.validate(); }).empty());

  using CP = ct::ContactParams;
  const std::string w = "sphfem::contact::ContactParams: ";
  CHECK(message([] { CP{.contact_radius = 0}.validate(); }) == w + "contact_radius must be finite and > 0 (got 0)");
  CHECK(message([] { CP{.contact_radius = NAN}.validate(); }) == w + "contact_radius must be finite and > 0 (got nan)");
  CHECK(message([] { CP{.margin = -0.1}.validate(); }) == w + "margin must be finite and >= 0 (got -0.1)");
  CHECK(message([] { CP{.max_depth = -2}.validate(); }) == w + "max_depth must be finite and > 0 (got -2)");
  CHECK(message([] { CP{.pass_tolerance = -0.01}.validate(); }) == w + "pass_tolerance must be finite and >= 0 (got -0.01)");
  CHECK(message([] { CP{.max_passes = 0}.validate(); }) == w + "max_passes must be >= 1 (got 0)");
  CHECK(message([] { CP{.max_solver_iterations = 0}.validate(); }) == w + "max_solver_iterations must be >= 1 (got 0)");
  CHECK(message([] { CP{.restitution = 1.5}.validate(); }) == w + "restitution must lie in [0, 1] (got 1.5)");
  CHECK(message([] { CP{.restitution = -0.5}.validate(); }) == w + "restitution must lie in [0, 1] (got -0.5)");
  CHECK(message([] { CP{}.validate(); }).empty());
  // The coupling validates on construction.
  CHECK(message([] { (void)ct::ContactMechanics<S>(CP{.max_passes = 0}); }) == w + "max_passes must be >= 1 (got 0)");

  using DP = ct::CoupledParams;
  CHECK(message([] { DP{.structure_substeps = 0}.validate(); }) ==
        "sphfem::contact::CoupledParams: structure_substeps must be >= 1 (got 0)");
  CHECK(message([] { DP{.check_depth = -1}.validate(); }) ==
        "sphfem::contact::CoupledParams: check_depth must be finite and > 0 (got -1)");
  CHECK(message([] { DP{}.validate(); }).empty());
}

TEST_CASE("The force form and the displacement form of the active-set solve agree") {
  // Two regimes: few contacts on a long face (the automatic choice is the force
  // form) and many contacts on a few segments (the displacement form).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const Index n_nodes : {Index(40), Index(4)}) {
    const Index n_dofs = 2 * n_nodes;
    Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(n_dofs, n_dofs, [&] { return u(rng); });
    MatrixCompliance mock{1e-7 * (A * A.transpose() / double(n_dofs) + Eigen::MatrixXd::Identity(n_dofs, n_dofs))};
    const Index n_particles = n_nodes == 40 ? 30 : 200;
    VecX mass(n_particles);
    std::vector<ct::Contact<S>> cs;
    for (Index p = 0; p < n_particles; ++p) {
      mass[p] = 0.01 * (1.5 + u(rng));
      const Index a = std::uniform_int_distribution<Index>(0, n_nodes - 2)(rng);
      ct::Contact<S> c = contact(p, 0.5 + 0.5 * u(rng), 1e-4 * u(rng), a, a + 1);
      const double phi = 0.3 * u(rng);
      c.normal = Vec(std::sin(phi), std::cos(phi));
      cs.push_back(c);
    }
    CAPTURE(n_nodes);
    ct::SolveParams<double> sp{.dt = 2e-4, .gap_tolerance = 1e-14};
    std::vector<ct::ContactSolution<S>> sols;
    for (const auto form : {ct::SolveForm::force, ct::SolveForm::displacement, ct::SolveForm::automatic}) {
      ct::ComplianceColumns<double, MatrixCompliance> cols(mock, n_dofs);
      sp.form = form;
      sols.push_back(ct::solve_contacts<S>(cs, mass, cols, sp));
      CHECK(sols.back().converged);
    }
    CHECK(sols[0].n_active > 1);
    CHECK(sols[0].n_active < static_cast<Index>(cs.size()));
    double scale = 0;
    for (double l : sols[1].lambda) scale = std::max(scale, l);
    for (std::size_t f : {std::size_t(0), std::size_t(2)}) {
      CHECK(sols[f].n_active == sols[1].n_active);
      for (std::size_t k = 0; k < cs.size(); ++k) CHECK(std::abs(sols[f].lambda[k] - sols[1].lambda[k]) < 1e-10 * scale);
      CHECK((sols[f].nodal_force - sols[1].nodal_force).cwiseAbs().maxCoeff() < 1e-10 * scale);
    }
  }
}

TEST_CASE("Bad contact input is rejected before any work") {
  MatrixCompliance mock{Eigen::MatrixXd::Identity(4, 4)};
  ct::ComplianceColumns<double, MatrixCompliance> cols(mock, 4);
  VecX mass = VecX::Constant(2, 1.0);
  const std::vector<ct::Contact<S>> unordered{contact(1, 0.5, -1), contact(0, 0.5, -1)};
  CHECK_THROWS_AS((void)ct::solve_contacts<S>(unordered, mass, cols, {.dt = 1}), std::invalid_argument);
  const std::vector<ct::Contact<S>> one{contact(0, 0.5, -1)};
  CHECK_THROWS_AS((void)ct::solve_contacts<S>(one, mass, cols, {.dt = 0}), std::invalid_argument);
  VecX zero_mass = VecX::Zero(2);
  CHECK_THROWS_AS((void)ct::solve_contacts<S>(one, zero_mass, cols, {.dt = 1}), std::invalid_argument);
  const std::vector<ct::Contact<S>> far{contact(0, 0.5, -1, 0, 7)};
  CHECK_THROWS_AS((void)ct::solve_contacts<S>(far, mass, cols, {.dt = 1}), std::invalid_argument);
  CHECK(cols.calls() == 0);
}

TEST_CASE("A solve with kept scratch and solution gives the bits of a fresh solve, whatever the sizes before") {
  // Problems of shrinking and growing contact sets, in both forms and through the
  // fallback, solved one after another into one scratch, one solution and one
  // (cleared) compliance cache: stale entries from a larger or smaller problem must not leak in.
  ct::SolveScratch<double> scratch;
  ct::ContactSolution<S> kept;
  const RandomProblem big = random_problem(7);
  ct::ComplianceColumns<double, MatrixCompliance> kept_cols(big.mock, big.n_dofs);
  struct Case {
    std::size_t contacts;
    ct::SolveForm form;
    int max_iterations;
  };
  const Case cases[] = {{150, ct::SolveForm::automatic, 50}, {12, ct::SolveForm::force, 50},
                        {150, ct::SolveForm::displacement, 50}, {3, ct::SolveForm::automatic, 50},
                        {80, ct::SolveForm::automatic, 1}, {150, ct::SolveForm::force, 50}, {40, ct::SolveForm::displacement, 50}};
  int compared = 0;
  for (const Case& c : cases) {
    const std::vector<ct::Contact<S>> cs(big.contacts.begin(), big.contacts.begin() + static_cast<std::ptrdiff_t>(c.contacts));
    const ct::SolveParams<double> params{.dt = 2e-4, .max_iterations = c.max_iterations, .gap_tolerance = 1e-14, .form = c.form};
    ct::ComplianceColumns<double, MatrixCompliance> fresh_cols(big.mock, big.n_dofs);
    const auto fresh = ct::solve_contacts<S>(cs, big.mass, fresh_cols, params);
    kept_cols.clear();
    ct::solve_contacts_into<S>(cs, big.mass, kept_cols, params, scratch, kept);
    REQUIRE(fresh.lambda.size() == cs.size());
    CHECK(kept.lambda == fresh.lambda);
    CHECK(kept.gap == fresh.gap);
    CHECK(kept.acceleration == fresh.acceleration);
    CHECK(kept.nodal_force == fresh.nodal_force);
    CHECK(kept.n_active == fresh.n_active);
    CHECK(kept.iterations == fresh.iterations);
    CHECK(kept.converged == fresh.converged);
    CHECK(kept.fallback == fresh.fallback);
    CHECK(kept.force_on_fluid == fresh.force_on_fluid);
    CHECK(kept.force_on_structure == fresh.force_on_structure);
    compared += fresh.n_active > 0;
  }
  CHECK(compared == 7);
}
