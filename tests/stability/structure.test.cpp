// Structural stability guards (include/sphfem/fem/stability.hpp): ω_max from the
// eigenproblem and the element bound, the central-difference edge 2/ω_max, the
// Wilson-θ θ >= 1.37 condition, the up-front guard and the energy monitor, and
// degenerate structures (one element thick, ζ = 0 and overdamped, E/ρ over 10
// orders of magnitude, float scalars, empty or unconstrained structures).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

#include <sphfem/fem.hpp>
#include <sphfem/fem/stability.hpp>
#include <sphfem/scenes/paper.hpp>

using sphfem::Index;
namespace fem = sphfem::fem;
using S = sphfem::Space2d;
using Eas = fem::Q4Eas<S>;
using VectorX = Eigen::VectorXd;

namespace {

// The paper's 10 mm rubber plate (sphfem/scenes/paper.hpp) with its base at the
// origin, clamped at the bottom, linear, meshed 2 x 10 unless asked; E, density
// and mesh are what the checks vary.
template <class Sp = S>
fem::Structure<Sp, fem::Q4Eas<Sp>> plate(double E = sphfem::scenes::paper_plate().material.E,
                                        double rho = sphfem::scenes::paper_plate().material.rho, Index nx = 2,
                                        Index ny = 10, bool lumped = true, bool nonlinear = false) {
  sphfem::scenes::Plate spec = sphfem::scenes::paper_plate();
  spec.shape.x0 = 0;
  spec.material.E = E;
  spec.material.rho = rho;
  spec.nx = nx;
  spec.ny = ny;
  const fem::Rectangle<Sp> r = sphfem::scenes::plate_rectangle<Sp>(spec);
  fem::Constraints<Sp> c;
  c.clamp(r.edge_nodes(fem::Edge::bottom));
  return {fem::make_rectangle(r), sphfem::scenes::plate_material<Sp>(spec), c,
          {.nonlinear = nonlinear, .lumped_mass = lumped}};
}

// Max |u| growth over `steps` steps from a small random displacement; stops at 1e6.
template <class Solver>
double growth(Solver& s, double dt, int steps) {
  VectorX u = 1e-5 * VectorX::Random(s.num_dofs());
  s.set_state(u, VectorX::Zero(s.num_dofs()));
  const double u0 = s.displacement().cwiseAbs().maxCoeff();
  double peak = 0;
  for (int n = 0; n < steps && peak < 1e6 * u0; ++n) {
    s.step(dt, VectorX::Zero(s.num_dofs()));
    peak = std::max(peak, s.displacement().cwiseAbs().maxCoeff());
  }
  return peak / u0;
}

// |u| at the end of `steps` steps over the initial |u| (an implicit scheme at a large
// dt has a start transient: the initial acceleration times dt², then decays).
template <class Solver>
double final_ratio(Solver& s, double dt, int steps) {
  VectorX u = 1e-5 * VectorX::Random(s.num_dofs());
  s.set_state(u, VectorX::Zero(s.num_dofs()));
  const double u0 = s.displacement().cwiseAbs().maxCoeff();
  for (int n = 0; n < steps; ++n) s.step(dt, VectorX::Zero(s.num_dofs()));
  return s.displacement().cwiseAbs().maxCoeff() / u0;
}

bool contains(const std::string& s, const char* what) { return s.find(what) != std::string::npos; }

}  // namespace

TEST_CASE("the element-by-element bound is an upper bound on omega_max, within a factor 2") {
  for (bool lumped : {true, false})
    for (Index ny : {1, 10, 30}) {
      const auto st = plate(5e6, 1300, 2, ny, lumped);
      const double w = st.max_frequency();
      const fem::FrequencyBound b = fem::element_frequency_bound(st);
      MESSAGE("lumped ", lumped, ", 2 x ", ny, ": omega_max = ", w, " rad/s, element bound = ", b.omega, " (ratio ",
              b.omega / w, ")");
      CHECK(b.omega >= w * (1 - 1e-12));
      CHECK(b.omega <= 2 * w);
    }
}

TEST_CASE("central difference stays bounded at 0.999 x 2/omega_max and the monitor stops it at 1.001 x") {
  const auto st = plate();
  const double limit = fem::central_difference_limit(st, fem::OmegaSource::eigenproblem);
  {
    fem::Solver<S, Eas, fem::CentralDifference> s(st);
    CHECK(growth(s, 0.999 * limit, 3000) < 100);
  }
  fem::Solver<S, Eas, fem::CentralDifference> s(st);
  s.set_state(1e-5 * VectorX::Random(s.num_dofs()), VectorX::Zero(s.num_dofs()));
  fem::StructureMonitor mon(s, 1.001 * limit);
  std::string msg;
  try {
    for (int n = 0; n < 3000; ++n) mon.step(s, VectorX::Zero(s.num_dofs()));
  } catch (const std::runtime_error& e) {
    msg = e.what();
  }
  MESSAGE(msg);
  REQUIRE(!msg.empty());
  CHECK(contains(msg, "sphfem::fem::StructureMonitor: step "));
  CHECK(contains(msg, "exceeds the budget"));
  CHECK(contains(msg, "central-difference limit 2/ω_max"));
  CHECK(contains(msg, "use Wilson-θ (θ >= 1.37) or Δt <="));
}

TEST_CASE("the monitor passes a bounded central-difference run just inside the limit, where raw energy swings") {
  const auto st = plate();
  const double limit = fem::central_difference_limit(st);
  fem::Solver<S, Eas, fem::CentralDifference> s(st);
  s.set_state(1e-5 * VectorX::Random(s.num_dofs()), VectorX::Zero(s.num_dofs()));
  fem::StructureMonitor mon(s, 0.99 * limit);
  for (int n = 0; n < 2000; ++n) mon.step(s, VectorX::Zero(s.num_dofs()));
  MESSAGE("max energy excess over the budget: ", mon.max_excess() * 100, " %");
  CHECK(mon.max_excess() < 1e-6);
}

TEST_CASE("check_fixed_dt refuses central difference above 2/omega_max unless overridden") {
  const auto st = plate();
  fem::Solver<S, Eas, fem::CentralDifference> s(st);
  const double limit = 2 / st.max_frequency();
  CHECK_NOTHROW(fem::check_fixed_dt(s, 0.99 * limit));
  std::string msg;
  try {
    fem::check_fixed_dt(s, 3 * limit);
  } catch (const std::invalid_argument& e) {
    msg = e.what();
  }
  MESSAGE(msg);
  CHECK(contains(msg, "sphfem::fem::check_fixed_dt: dt must be <= "));
  CHECK(contains(msg, "exceeds the central-difference limit 2/ω_max = "));
  CHECK(contains(msg, "for this mesh; use Wilson-θ (θ >= 1.37) or Δt <= "));
  const fem::StructureLimits l = fem::check_fixed_dt(s, 3 * limit, sphfem::Override::allow);
  CHECK((l.limit) / (limit) == doctest::Approx(1).epsilon(1e-12));
  // The element bound gives a smaller, safe limit.
  const fem::StructureLimits lb = fem::check_fixed_dt(s, 0.5 * limit, sphfem::Override::refuse, fem::OmegaSource::element_bound);
  CHECK(lb.omega_is_bound);
  CHECK(lb.limit <= limit);
  CHECK_THROWS_AS(fem::check_fixed_dt(s, 0), std::invalid_argument);
}

namespace {
// The reference: Eigen's general eigensolver (Hessenberg reduction and Schur form).
double eigen_radius(const Eigen::Matrix3d& A) {
  return Eigen::EigenSolver<Eigen::Matrix3d>(A, false).eigenvalues().cwiseAbs().maxCoeff();
}
}  // namespace

TEST_CASE("The 3x3 spectral radius from the characteristic cubic equals Eigen's eigensolver to round-off") {
  // Random matrices with entries in [-1, 1], and ones built with a chosen spectrum:
  // three real roots, a complex pair outside and inside the real root, repeated roots.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  double worst = 0;
  for (int n = 0; n < 20000; ++n) {
    Eigen::Matrix3d A;
    for (int k = 0; k < 9; ++k) A(k / 3, k % 3) = u(rng);
    const double ref = eigen_radius(A);
    worst = std::max(worst, std::abs(fem::detail::spectral_radius3(A) - ref) / std::max(ref, A.norm()));
  }
  MESSAGE("random 3x3 matrices: largest |difference| / max(radius, ||A||) = ", worst);
  CHECK(worst < 1e-13);
  Eigen::Matrix3d T;
  T << 0.3, 0.8, -0.2, 0.1, -0.5, 0.7, 0.4, 0.2, 0.9;  // a fixed similarity
  const auto with_spectrum = [&](double r, double re, double im) {
    Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
    J(0, 0) = r;
    J(1, 1) = re, J(1, 2) = im, J(2, 1) = -im, J(2, 2) = re;
    return Eigen::Matrix3d(T * J * T.inverse());
  };
  CHECK(fem::detail::spectral_radius3(with_spectrum(0.5, 0.6, 0.8)) == doctest::Approx(1.0).epsilon(1e-13));
  CHECK(fem::detail::spectral_radius3(with_spectrum(-1.0, 0.3, 0.4)) == doctest::Approx(1.0).epsilon(1e-13));
  // A Jordan block (the Wilson-theta matrices where the principal pair meets on the
  // real axis) is at round-off; a repeated root with independent eigenvectors is not:
  // the cubic's coefficients carry it only to eps^(1/m) for multiplicity m.
  Eigen::Matrix3d jordan;
  jordan << -1, 1, 0, 0, -1, 0, 0, 0, 0.5;
  CHECK(fem::detail::spectral_radius3(Eigen::Matrix3d(T * jordan * T.inverse())) ==
        doctest::Approx(1.0).epsilon(1e-13));
  CHECK(fem::detail::spectral_radius3(with_spectrum(0.2, -0.9, 0.0)) == doctest::Approx(0.9).epsilon(1e-7));
  CHECK(fem::detail::spectral_radius3(Eigen::Matrix3d::Identity() * -0.7) == doctest::Approx(0.7).epsilon(1e-5));
  CHECK(fem::detail::spectral_radius3(Eigen::Matrix3d::Zero()) == 0);
  Eigen::Matrix3d nil = Eigen::Matrix3d::Zero();
  nil(0, 1) = nil(1, 2) = 1;  // nilpotent: every eigenvalue is 0
  CHECK(fem::detail::spectral_radius3(nil) == 0);
}

TEST_CASE("Wilson-theta's spectral radius equals Eigen's on the amplification matrix over omega dt 1e-2 .. 1e6") {
  double worst = 0;
  for (double theta : {1.0, 1.2, 1.35, 1.366, 1.37, 1.4, 1.42, 2.0})
    for (int k = 0; k <= 160; ++k) {
      const double w = std::pow(10.0, -2.0 + k * 8.0 / 160);
      const Eigen::Matrix3d A = fem::detail::wilson_amplification(theta, w);
      worst = std::max(worst, std::abs(fem::wilson_spectral_radius(theta, w) - eigen_radius(A)));
    }
  MESSAGE("Wilson-theta amplification matrices: largest |difference| in the spectral radius = ", worst);
  CHECK(worst < 1e-12);
}

TEST_CASE("Wilson-theta: the critical omega dt is infinite for theta >= 1.366 and finite below") {
  CHECK(std::isinf(fem::wilson_critical_omega_dt(1.37)));
  CHECK(std::isinf(fem::wilson_critical_omega_dt(1.42)));
  double last = 0;
  for (double theta : {1.0, 1.1, 1.2, 1.3, 1.35}) {
    const double w = fem::wilson_critical_omega_dt(theta);
    MESSAGE("theta = ", theta, ": critical omega dt = ", w, " (dt/T = ", w / (2 * std::numbers::pi), ")");
    CHECK(std::isfinite(w));
    CHECK(w > last);  // the stable range widens as theta approaches 1.366
    last = w;
    CHECK(fem::wilson_spectral_radius(theta, 0.99 * w) <= 1 + 1e-9);
    CHECK(fem::wilson_spectral_radius(theta, 1.01 * w) > 1);
  }
  // theta = 1 is the linear acceleration method: Omega_crit = 2 sqrt(3).
  CHECK((fem::wilson_critical_omega_dt(1.0)) / (2 * std::sqrt(3.0)) == doctest::Approx(1).epsilon(1e-6));
}

TEST_CASE("Wilson-theta 1.2 is refused at a large dt/T_min, bounded just inside its edge, stopped just outside") {
  const auto st = plate();
  const double wmax = st.max_frequency();
  const double wc = fem::wilson_critical_omega_dt(1.2);
  fem::Solver<S, Eas, fem::WilsonTheta> s(st, fem::WilsonTheta{.theta = 1.2});
  std::string msg;
  try {
    fem::check_fixed_dt(s, 10 * 2 * std::numbers::pi / wmax);
  } catch (const std::invalid_argument& e) {
    msg = e.what();
  }
  MESSAGE(msg);
  CHECK(contains(msg, "Wilson-θ (θ = 1.2 < 1.37)"));
  CHECK(contains(msg, "use θ >= 1.37 (the paper's 1.42)"));
  CHECK_NOTHROW(fem::check_fixed_dt(s, 0.98 * wc / wmax));
  CHECK(growth(s, 0.98 * wc / wmax, 2000) < 10);
  fem::Solver<S, Eas, fem::WilsonTheta> s2(st, fem::WilsonTheta{.theta = 1.2});
  s2.set_state(1e-5 * VectorX::Random(s2.num_dofs()), VectorX::Zero(s2.num_dofs()));
  fem::StructureMonitor mon(s2, 1.05 * wc / wmax);
  CHECK_THROWS_WITH_AS([&] { for (int n = 0; n < 4000; ++n) mon.step(s2, VectorX::Zero(s2.num_dofs())); }(),
                       doctest::Contains("use θ >= 1.37"), std::runtime_error);
  // theta = 1.42 at dt/T_min = 100: accepted and bounded.
  fem::Solver<S, Eas, fem::WilsonTheta> s3(st);
  const double big = 100 * 2 * std::numbers::pi / wmax;
  CHECK_NOTHROW(fem::check_fixed_dt(s3, big));
  CHECK(final_ratio(s3, big, 200) < 1);
}

TEST_CASE("Newmark average acceleration is accepted at any dt; Newmark with 2 beta < gamma has its limit") {
  const auto st = plate();
  const double wmax = st.max_frequency();
  fem::Solver<S, Eas, fem::Newmark> avg(st);
  CHECK(std::isinf(fem::check_fixed_dt(avg, 1e3 / wmax).limit));
  fem::Solver<S, Eas, fem::Newmark> lin(st, fem::Newmark{.beta = 1.0 / 6, .gamma = 0.5});
  const double lim = fem::check_fixed_dt(lin, 1e-3 / wmax).limit;
  CHECK((lim * wmax) / (2 * std::sqrt(3.0)) == doctest::Approx(1).epsilon(1e-12));
  CHECK(growth(lin, 0.99 * lim, 2000) < 100);
  CHECK(growth(lin, 1.01 * lim, 2000) > 1e5);
}

TEST_CASE("a structural run under a constant load stays within the work of the load (damped and undamped)") {
  // The paper's extra case: 50 N suddenly applied at the tip, geometrically nonlinear.
  for (double zeta : {0.0, 0.12, 1.5}) {
    fem::Solver<S, Eas, fem::WilsonTheta, fem::RayleighModal> s(plate(5e6, 1300, 2, 10, false, true), {},
                                                               fem::RayleighModal{.zeta = zeta});
    VectorX f = VectorX::Zero(s.num_dofs());
    s.structure().add_point_load(f, s.nearest_node({0.01, 0.1}), {0.5, 0});
    s.set_load(f);  // present from t = 0+: the trapezoidal work of the first step is then f·du
    const double T1 = 2 * std::numbers::pi / s.natural_frequencies(1)[0];
    fem::StructureMonitor mon(s, T1 / 50);
    for (int n = 0; n < 200; ++n) mon.step(s, f);
    const fem::Energy e = s.energy();
    MESSAGE("zeta = ", zeta, ": kinetic + strain = ", e.kinetic + e.strain, " J, external work ", e.external_work,
            " J, dissipated ", e.dissipated, " J, max excess ", mon.max_excess() * 100, " %");
    CHECK(e.kinetic + e.strain <= e.external_work - e.dissipated + 1e-3 * e.external_work);
    CHECK(e.dissipated >= 0);
    if (zeta == 0) CHECK(e.dissipated == 0);
    if (zeta >= 1) {
      // Overdamped in the first mode: the tip creeps to the static deflection without overshoot.
      const VectorX us = s.structure().solve_static(f);
      const Index tip = s.nearest_node({0.01, 0.1});
      CHECK(s.displacement()[2 * tip] <= us[2 * tip] * (1 + 1e-3));
    }
  }
}

TEST_CASE("central difference keeps its 2/omega_max edge with Rayleigh damping zeta = 0.25") {
  // Heavy stiffness-proportional damping of the top mode slows the growth just
  // above the edge (spectral radius 1 + (Omega - 2)/(zeta_max Omega) roughly), so
  // the outside point is 1.1 x here; the edge itself stays at Omega = 2.
  const auto st = plate();
  const double limit = fem::central_difference_limit(st);
  for (double f : {0.99, 1.1}) {
    fem::Solver<S, Eas, fem::CentralDifference, fem::RayleighModal> s(st, {}, fem::RayleighModal{.zeta = 0.25});
    const double g = growth(s, f * limit, 3000);
    MESSAGE("zeta 0.25, dt = ", f, " x 2/omega_max: growth ", g);
    if (f < 1) CHECK(g < 100);
    else CHECK(g > 1e5);
  }
}

TEST_CASE("degenerate structures: one element thick works, empty and unconstrained are refused clearly") {
  // One element through the thickness and along the height: bounded and on the edge.
  const auto one = plate(5e6, 1300, 1, 1);
  const double limit = fem::central_difference_limit(one);
  fem::Solver<S, Eas, fem::CentralDifference> s(one);
  CHECK(growth(s, 0.99 * limit, 2000) < 100);
  CHECK(fem::element_frequency_bound(one).omega >= one.max_frequency() * (1 - 1e-12));
  // An empty structure: no elements.
  CHECK_THROWS_WITH_AS(fem::Mesh<S>(Eigen::Matrix<double, 2, Eigen::Dynamic>(2, 0), {}),
                       doctest::Contains("nodes must be non-empty"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(fem::Mesh<S>(Eigen::Matrix<double, 2, 4>::Zero(), {}),
                       doctest::Contains("elements must be non-empty"), std::invalid_argument);
  // No constraints: a rigid-body motion.
  fem::Rectangle<S> r{.width = 0.01, .height = 0.1, .nx = 1, .ny = 2};
  CHECK_THROWS_AS((fem::Structure<S, Eas>(fem::make_rectangle(r), {.E = 5e6, .nu = 0.45, .rho = 1300}, {})),
                  std::invalid_argument);
  // Everything clamped: nothing moves, no limit.
  fem::Constraints<S> all;
  for (Index n = 0; n < 6; ++n) all.clamp(n);
  const fem::Structure<S, Eas> fixed(fem::make_rectangle(r), {.E = 5e6, .nu = 0.45, .rho = 1300}, all);
  CHECK(fixed.num_free() == 0);
  CHECK(fem::element_frequency_bound(fixed).omega == 0);
}

TEST_CASE("the central-difference edge scales as 1/sqrt(E/rho) over 10 orders of magnitude of E/rho") {
  const double ref = fem::central_difference_limit(plate(5e6, 1300));
  for (double E : {1e2, 1e5, 1e8, 1e11, 1e12}) {
    const auto st = plate(E, 1300);
    const double limit = fem::central_difference_limit(st);
    const double expect = ref * std::sqrt(5e6 / E);
    MESSAGE("E = ", E, " Pa (E/rho = ", E / 1300, "): 2/omega_max = ", limit, " s, scaled reference ", expect);
    CHECK((limit) / (expect) == doctest::Approx(1).epsilon(1e-6));
    fem::Solver<S, Eas, fem::CentralDifference> s(st);
    CHECK(growth(s, 0.99 * limit, 1500) < 100);
    fem::Solver<S, Eas, fem::CentralDifference> s2(st);
    CHECK(growth(s2, 1.01 * limit, 1500) > 1e5);
  }
}

TEST_CASE("float scalars: the limits agree with double (eigenproblem 1 %, element bound 1e-4)") {
  using Sf = sphfem::Space2f;
  const auto sf = plate<Sf>();
  const auto sd = plate<S>();
  const double lf = fem::central_difference_limit(sf), ld = fem::central_difference_limit(sd);
  MESSAGE("float 2/omega_max = ", lf, ", double ", ld);
  // The dense float eigen-solve of ~300 dofs loses about 3 digits (0.16 % measured).
  CHECK((lf) / (ld) == doctest::Approx(1).epsilon(1e-2));
  CHECK((fem::element_frequency_bound(sf).omega) / (fem::element_frequency_bound(sd).omega) == doctest::Approx(1).epsilon(1e-4));
}
