// Dynamics of meshed structures: cantilever natural frequencies, the explicit
// stability limit, Newmark energy conservation, Rayleigh damping measured back
// by the paper's eq. 23, and the zero cost of NoDamping.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <sphfem/fem.hpp>
#include <sphfem/scenes/paper.hpp>

using S = sphfem::Space2d;
using sphfem::Index;
namespace fem = sphfem::fem;
using VectorX = Eigen::VectorXd;
using Eas = fem::Q4Eas<S>;

namespace {

// The paper's 10 mm plate with its base at the origin.
sphfem::scenes::Plate paper_at_origin(Index nx = sphfem::scenes::paper_plate().nx,
                                      Index ny = sphfem::scenes::paper_plate().ny) {
  sphfem::scenes::Plate p = sphfem::scenes::paper_plate();
  p.shape.x0 = 0;
  p.nx = nx;
  p.ny = ny;
  return p;
}

// That plate clamped at the bottom (4 x 30 Q4Eas unless a coarser mesh is asked for).
fem::Structure<S, Eas> plate(bool nonlinear, bool lumped = false, Index nx = sphfem::scenes::paper_plate().nx,
                             Index ny = sphfem::scenes::paper_plate().ny) {
  const sphfem::scenes::Plate spec = paper_at_origin(nx, ny);
  const fem::Rectangle<S> r = sphfem::scenes::plate_rectangle<S>(spec);
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::bottom));
  return {fem::make_rectangle(r), sphfem::scenes::plate_material<S>(spec), c, {.nonlinear = nonlinear, .lumped_mass = lumped}};
}

// Successive positive peaks (parabolic interpolation) of a sampled signal.
std::vector<double> peaks(const std::vector<double>& x) {
  std::vector<double> p;
  for (std::size_t i = 1; i + 1 < x.size(); ++i)
    if (x[i] > x[i - 1] && x[i] >= x[i + 1] && x[i] > 0) {
      const double a = x[i - 1], b = x[i], c = x[i + 1];
      const double den = a - 2 * b + c;
      p.push_back(den != 0 ? b - (a - c) * (a - c) / (8 * den) : b);
    }
  return p;
}

}  // namespace

// Reference: Euler-Bernoulli cantilever, beta_1 L = 1.875104, beta_2 L = 4.694091.
// Reached on 50 x 2 Q4-EAS: +0.028 % and -0.009 %; the bounds are about 4x those.
TEST_CASE("the first two natural frequencies of a slender cantilever are within 0.1 and 0.04 percent of beta_n L") {
  const double L = 1, h = 0.02, E = 1e7, rho = 1000;
  fem::Rectangle<S> r{.origin = {0, -h / 2}, .width = L, .height = h, .nx = 50, .ny = 2};
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::left));
  fem::Structure<S, Eas> s(fem::make_rectangle(r), {.E = E, .nu = 0.3, .rho = rho, .plane = fem::Plane::stress}, c,
                           {.nonlinear = false});
  const VectorX w = s.natural_frequencies(6);
  const double scale = std::sqrt(E * h * h * h / 12 / (rho * h)) / (L * L);
  // The in-plane mesh also has axial modes; pick the bending ones by value.
  const double b1 = std::sqrt(w[0] / scale), b2 = std::sqrt(w[1] / scale);
  MESSAGE("beta_1 L = ", b1, " (1.875104, ", (b1 / 1.875104 - 1) * 100, " %), beta_2 L = ", b2, " (4.694091, ",
          (b2 / 4.694091 - 1) * 100, " %)");
  CHECK(std::abs(b1 / 1.875104 - 1) < 1e-3);
  CHECK(std::abs(b2 / 4.694091 - 1) < 4e-4);
}

TEST_CASE("central difference is stable just below 2/omega_max and grows just above") {
  const auto s0 = plate(false, true, 2, 10);
  const double wmax = s0.max_frequency();
  for (double f : {0.99, 1.01}) {
    fem::Solver<S, Eas, fem::CentralDifference> s(s0);
    VectorX u = 1e-4 * VectorX::Random(s.num_dofs());
    s.set_state(u, VectorX::Zero(s.num_dofs()));
    const double u0 = s.displacement().cwiseAbs().maxCoeff();
    double peak = 0;
    for (int n = 0; n < 2000; ++n) {
      s.step(f * 2 / wmax, VectorX::Zero(s.num_dofs()));
      peak = std::max(peak, s.displacement().cwiseAbs().maxCoeff());
      if (peak > 1e6 * u0) break;
    }
    MESSAGE("dt = ", f, " x 2/omega_max (omega_max = ", wmax, " rad/s): max |u| / |u0| = ", peak / u0);
    if (f < 1) CHECK(peak < 100 * u0);
    else CHECK(peak > 1e6 * u0);
  }
}

TEST_CASE("Newmark average acceleration conserves energy to round-off on a linear structure") {
  const auto st = plate(false);
  const double T1 = 2 * std::numbers::pi / st.natural_frequencies(1)[0];
  {  // free vibration, undamped
    fem::Solver<S, Eas, fem::Newmark> s(st);
    s.set_state(1e-3 * VectorX::Random(s.num_dofs()), VectorX::Zero(s.num_dofs()));
    const double e0 = s.energy().kinetic + s.energy().strain;
    double worst = 0;
    for (int n = 0; n < 400; ++n) {
      s.step(T1 / 40, VectorX::Zero(s.num_dofs()));
      const fem::Energy e = s.energy();
      worst = std::max(worst, std::abs(e.kinetic + e.strain - e0) / e0);
    }
    MESSAGE("undamped free vibration, 10 periods: max |dE|/E = ", worst);
    CHECK(worst < 1e-11);
  }
  {  // damped and loaded: kinetic + strain + dissipated - external work stays 0
    fem::Solver<S, Eas, fem::Newmark, fem::RayleighModal> s(st, {}, {.zeta = 0.12});
    VectorX f = VectorX::Zero(s.num_dofs());
    f[2 * s.nearest_node({0.01, 0.1})] = 5;
    double worst = 0, w = 0;
    for (int n = 0; n < 400; ++n) {
      s.step(T1 / 40, f);
      const fem::Energy e = s.energy();
      w = e.external_work;
      worst = std::max(worst, std::abs(e.kinetic + e.strain + e.dissipated - e.external_work));
    }
    MESSAGE("damped step load: max |K + U + D - W| / W = ", worst / w);
    CHECK(worst < 1e-10 * w);
  }
}

// Reference: the zeta = 0.12 set, recovered from the logarithmic decrement of
// successive tip peaks, zeta = eta / sqrt(4 pi^2 + eta^2). Reached: -0.053 % on
// both peak pairs; the bound, 0.2 %, is about 4x that.
TEST_CASE("Rayleigh damping with zeta = 0.12 is recovered within 0.2 percent by eq. 23 on the clamped plate") {
  const auto st = plate(false);
  Eigen::MatrixXd modes;
  const VectorX w = st.natural_frequencies(3, &modes);
  MESSAGE("plate natural frequencies (Hz): ", w[0] / (2 * std::numbers::pi), ", ", w[1] / (2 * std::numbers::pi), ", ",
          w[2] / (2 * std::numbers::pi));
  const double T1 = 2 * std::numbers::pi / w[0], dt = T1 / 200;
  // Start from the first mode shape (1 mm at the tip), so that the peaks are one mode's.
  const Index tip = st.mesh().nearest_node({0.01, 0.1});
  VectorX u0 = st.expand(modes.col(0), VectorX::Zero(st.num_dofs()));
  u0 *= 1e-3 / u0[2 * tip];
  auto record = [&](auto& s) {
    s.set_state(u0, VectorX::Zero(s.num_dofs()));
    std::vector<double> x{u0[2 * tip]};
    for (int n = 0; n < 1300; ++n) {
      s.step(dt, VectorX::Zero(s.num_dofs()));
      x.push_back(s.displacement()[2 * tip]);
    }
    return peaks(x);
  };
  fem::Solver<S, Eas, fem::WilsonTheta, fem::RayleighModal> damped(st, {}, {.zeta = 0.12});
  const std::vector<double> p = record(damped);
  REQUIRE(p.size() >= 3);
  for (std::size_t i = 0; i + 1 < 3; ++i) {
    const double eta = std::log(p[i] / p[i + 1]);
    const double zeta = eta / std::sqrt(4 * std::numbers::pi * std::numbers::pi + eta * eta);
    MESSAGE("peaks ", i, "-", i + 1, ": zeta = ", zeta, " (", (zeta / 0.12 - 1) * 100, " %)");
    CHECK(std::abs(zeta / 0.12 - 1) < 2e-3);
  }
  // No damping: the only decay is Wilson-theta's own, 0.0017 % per cycle at dt/T = 0.005
  // (integrators.test.cpp's amplification matrix; 0.013 % at dt/T = 0.01 in the table).
  fem::Solver<S, Eas> undamped(st);
  const std::vector<double> q = record(undamped);
  REQUIRE(q.size() >= 6);
  const double decay = 1 - std::pow(q[5] / q[0], 1.0 / 5);
  MESSAGE("undamped: amplitude decay per cycle ", decay * 100, " %");
  CHECK(std::abs(decay) < 5e-5);
}

TEST_CASE("NoDamping costs no storage") {
  using Plain = fem::Solver<S, Eas, fem::WilsonTheta, fem::NoDamping>;
  using Damped = fem::Solver<S, Eas, fem::WilsonTheta, fem::Rayleigh>;
  static_assert(std::is_empty_v<fem::NoDamping>);
  static_assert(std::is_empty_v<Plain::DampingStorage>);
  static_assert(sizeof(Damped) >= sizeof(Plain) + sizeof(Eigen::SparseMatrix<double>));
  static_assert(fem::DampingModel<fem::NoDamping> && fem::DampingModel<fem::Rayleigh> &&
                fem::DampingModel<fem::RayleighModal>);
  static_assert(fem::TimeIntegrator<fem::WilsonTheta> && fem::TimeIntegrator<fem::Newmark> &&
                fem::TimeIntegrator<fem::CentralDifference>);
  static_assert(fem::Element<fem::Q4<S>> && fem::Element<Eas>);
  // Same answers as Rayleigh{0, 0}.
  Plain a(plate(true));
  Damped b(plate(true), {}, {.alpha0 = 0, .alpha1 = 0});
  VectorX f = VectorX::Zero(a.num_dofs());
  f[2 * a.nearest_node({0.01, 0.1})] = 10;
  for (int n = 0; n < 20; ++n) {
    a.step(1e-4, f);
    b.step(1e-4, f);
  }
  CHECK((a.displacement() - b.displacement()).norm() <= 1e-12 * a.displacement().norm());
  CHECK(a.energy().dissipated == 0);
}

TEST_CASE("an element that inverts stops the run with a runtime_error naming element, step and time") {
  Eigen::Matrix<double, 2, Eigen::Dynamic> x(2, 4);
  x << 0, 1, 1, 0, 0, 0, 1, 1;
  fem::Constraints<S> c;
  c.clamp(0).clamp(1);
  fem::Solver<S, Eas, fem::WilsonTheta> s(
      fem::Structure<S, Eas>(fem::Mesh<S>(x, {{0, 1, 2, 3}}), {.E = 1e3, .nu = 0.3, .rho = 1}, c));
  VectorX f = VectorX::Zero(s.num_dofs());
  f[5] = f[7] = -1e6;  // crushes the element
  s.step(1e-3, VectorX::Zero(s.num_dofs()));
  try {
    s.step(1.0, f);
    FAIL("no exception");
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    MESSAGE(what);
    CHECK(what.find("element 0 inverted") != std::string::npos);
    CHECK(what.find("step 2") != std::string::npos);
    CHECK(what.find("t = 1.001 s") != std::string::npos);
  }
}

TEST_CASE("the nonlinear Rayleigh stiffness term does not damp a rigid rotation of a deformed plate") {
  // At u = R X - X (60 degrees) the velocity of a further rigid spin, v = W x,
  // has zero Green–Lagrange strain rate: the material tangent used for damping
  // gives no force, while the small-strain K0 would.
  const sphfem::scenes::Plate spec = paper_at_origin();
  const fem::Rectangle<S> r = sphfem::scenes::plate_rectangle<S>(spec);
  fem::Constraints<S> c;
  c.fix(0, 0);  // keeps the model valid; this dof is left out of the check
  c.fix(0, 1).fix(1, 1);
  const fem::Structure<S, Eas> st(fem::make_rectangle(r), sphfem::scenes::plate_material<S>(spec), c);
  const double phi = std::numbers::pi / 3;
  Eigen::Matrix2d R, W;
  R << std::cos(phi), -std::sin(phi), std::sin(phi), std::cos(phi);
  W << 0, -1, 1, 0;
  VectorX u(st.num_dofs()), v(st.num_dofs());
  for (Index n = 0; n < st.mesh().num_nodes(); ++n) {
    u.segment<2>(2 * n) = R * st.mesh().node(n) - st.mesh().node(n);
    v.segment<2>(2 * n) = W * R * st.mesh().node(n);
  }
  Eigen::SparseMatrix<double> K = st.pattern(), Kmat = st.pattern();
  VectorX f;
  double w;
  st.assemble<true>(u, f, w, &K, &Kmat);
  const VectorX vr = st.restrict(v);
  // Rows of nodes away from the constrained ones (whose velocity the reduced product misses).
  VectorX a = st.expand(Kmat * vr, VectorX::Zero(st.num_dofs()));
  VectorX b = st.expand(st.initial_stiffness() * vr, VectorX::Zero(st.num_dofs()));
  a.head(2 * 2 * (r.nx + 1)).setZero();
  b.head(2 * 2 * (r.nx + 1)).setZero();
  const double objective = a.norm(), small_strain = b.norm();
  MESSAGE("|K_mat(u) v| = ", objective, ", |K0 v| = ", small_strain);
  CHECK(objective < 1e-10 * small_strain);
}

// Newton::stall_factor: a dynamic step still above the tolerances after
// max_iterations is accepted and counted (Solver::stalled_steps) when its residual
// is within stall_factor × force_tol of the force scale, and fails otherwise. The
// step: a suddenly loaded tip; the iteration limit is the largest that still stops
// short of convergence, and the acceptance is checked on both sides of the residual
// it reaches there (read from the failure message).
TEST_CASE("A Newton step stopped at max_iterations is accepted and counted within stall_factor x force_tol, and fails beyond") {
  const auto st = plate(true);
  VectorX f = VectorX::Zero(st.num_dofs());
  f[2 * st.mesh().nearest_node({0.01, 0.1})] = 100;  // N/m at the tip (PL²/EI = 2.4)
  const double dt = 0.002, force_tol = 1e-8;
  auto solver = [&](int max_iterations, double stall_factor) {
    return fem::Solver<S, Eas>(st, {}, {},
                               {.newton = {.force_tol = force_tol, .max_iterations = max_iterations,
                                           .stall_factor = stall_factor, .full = true}});
  };
  int limit = 0;
  double residual = 0, scale = 0;
  for (int m = 1; m <= 12; ++m) {
    auto strict = solver(m, 1);
    try {
      strict.step(dt, f);
      break;  // converged within m iterations
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      REQUIRE(what.find("Newton did not converge in " + std::to_string(m) + " iterations (residual ") != std::string::npos);
      REQUIRE(std::sscanf(what.c_str() + what.find("(residual "), "(residual %lf N, force scale %lf N", &residual, &scale) == 2);
      limit = m;
    }
  }
  REQUIRE(limit >= 1);
  REQUIRE(limit < 12);
  const double needed = residual / (force_tol * scale);  // the stall factor that accepts this residual
  MESSAGE("full Newton stops short after ", limit, " iterations: residual ", residual, " N of the force scale ", scale,
          " N, ", needed, " x force_tol");
  CHECK(needed > 1);
  auto refused = solver(limit, std::max(1.0, 0.5 * needed));
  CHECK_THROWS_AS(refused.step(dt, f), std::runtime_error);
  CHECK(refused.stalled_steps() == 0);
  auto accepted = solver(limit, 2 * needed);
  CHECK_NOTHROW(accepted.step(dt, f));
  CHECK(accepted.stalled_steps() == 1);
  CHECK(accepted.time() == doctest::Approx(dt));
  auto converged = solver(40, 100);
  converged.step(dt, f);
  CHECK(converged.stalled_steps() == 0);
  // The accepted state is the last correction's, near the converged one.
  const double du = (accepted.displacement() - converged.displacement()).cwiseAbs().maxCoeff();
  const double u = converged.displacement().cwiseAbs().maxCoeff();
  MESSAGE("accepted vs converged: max |du| = ", du, " m of max |u| = ", u, " m");
  CHECK(du < 5e-5 * u);  // reached 8.4e-6 of max |u|
}
