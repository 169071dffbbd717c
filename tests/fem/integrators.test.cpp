// Integrator properties on a single degree of freedom (one Q4 with all but one
// dof clamped, linear, lumped mass) through the real solver: Wilson-θ period
// elongation, amplitude decay and spectral radius against
// ../shared/data/wilson_theta_accuracy.csv, and the stability extremes.
#include <doctest/doctest.h>

#include <cmath>
#include <complex>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include <sphfem/fem.hpp>

using S = sphfem::Space2d;
using sphfem::Index;
namespace fem = sphfem::fem;
using VectorX = Eigen::VectorXd;

namespace {

// One 1 x 1 quad, everything clamped but node 1's x: an oscillator m u'' + k u = 0.
fem::Structure<S, fem::Q4<S>> oscillator() {
  Eigen::Matrix<double, 2, Eigen::Dynamic> x(2, 4);
  x << 0, 1, 1, 0, 0, 0, 1, 1;
  fem::Constraints<S> c;
  c.clamp(0).clamp(2).clamp(3).fix(1, 1);
  return {fem::Mesh<S>(x, {{0, 1, 2, 3}}), {.E = 1e3, .nu = 0.2, .rho = 10}, c, {.nonlinear = false, .lumped_mass = true}};
}

struct Accuracy {
  double pe = 0, ad = 0, rho = 0;  // period elongation and amplitude decay per cycle (%), spectral radius
};

// The amplification matrix of one step, built column by column from the solver.
template <class I>
Eigen::Matrix3d amplification(const I& integrator, double dt_over_T) {
  fem::Solver<S, fem::Q4<S>, I> s(oscillator(), integrator);
  const double k = s.structure().initial_stiffness().coeff(0, 0), m = s.structure().mass().coeff(0, 0);
  const double T = 2 * std::numbers::pi * std::sqrt(m / k), dt = dt_over_T * T;
  Eigen::Matrix3d A;
  const VectorX z = VectorX::Zero(s.num_dofs());
  for (int j = 0; j < 3; ++j) {
    VectorX st[3] = {z, z, z};
    st[j][2] = 1;  // dof 2 = node 1, x
    s.set_state(st[0], st[1], st[2]);
    s.step(dt, z);
    A.col(j) << s.displacement()[2], s.velocity()[2], s.acceleration()[2];
  }
  return A;
}

template <class I>
Accuracy accuracy(const I& integrator, double dt_over_T) {
  const Eigen::Matrix3d A = amplification(integrator, dt_over_T);
  const Eigen::Vector3cd lam = Eigen::EigenSolver<Eigen::Matrix3d>(A).eigenvalues();
  Accuracy a;
  int p = 0;  // principal root: the complex one with the larger modulus among complex pairs
  for (int i = 0; i < 3; ++i) {
    a.rho = std::max(a.rho, std::abs(lam[i]));
    if (lam[i].imag() > 0) p = i;
  }
  const double wdt = std::arg(lam[p]);  // omega_bar dt
  const double Tbar_over_T = 2 * std::numbers::pi * dt_over_T / wdt;
  a.pe = 100 * (Tbar_over_T - 1);
  const double xi = -std::log(std::abs(lam[p])) / wdt;
  a.ad = 100 * (1 - std::exp(-2 * std::numbers::pi * xi));
  return a;
}

std::map<double, std::vector<double>> wilson_table() {
  std::ifstream in(std::string(SPHFEM_DATA_DIR) + "/wilson_theta_accuracy.csv");
  REQUIRE(in);
  std::string line;
  std::getline(in, line);
  std::map<double, std::vector<double>> t;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> v;
    std::string cell;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    t[v[0]] = v;
  }
  return t;
}

}  // namespace

TEST_CASE("Wilson-theta period elongation, amplitude decay and spectral radius equal the published table") {
  // Columns: dt/T, PE 1.4, AD 1.4, xi 1.4, rho 1.4, PE 1.37, AD 1.37, PE trapezoidal.
  // The table is rounded to 3 decimals (percent) and 4 (spectral radius), so each
  // value is compared within half a unit of its last digit plus 1e-3 relative.
  const auto table = wilson_table();
  for (double r : {0.01, 0.1, 1.0}) {
    const auto& row = table.at(r);
    for (double theta : {1.4, 1.37}) {
      const Accuracy a = accuracy(fem::WilsonTheta{.theta = theta}, r);
      const double pe = theta == 1.4 ? row[1] : row[5], ad = theta == 1.4 ? row[2] : row[6];
      MESSAGE("theta ", theta, ", dt/T ", r, ": PE ", a.pe, " % (table ", pe, "), AD ", a.ad, " % (table ", ad,
              "), rho ", a.rho);
      CHECK(std::abs(a.pe - pe) <= 5e-4 + 1e-3 * pe);
      CHECK(std::abs(a.ad - ad) <= 5e-4 + 1e-3 * ad);
      if (theta == 1.4) CHECK(std::abs(a.rho - row[4]) <= 5e-5 + 1e-3 * row[4]);
    }
    const Accuracy n = accuracy(fem::Newmark{}, r);
    MESSAGE("Newmark average acceleration, dt/T ", r, ": PE ", n.pe, " % (table ", row[7], "), AD ", n.ad, " %");
    CHECK(std::abs(n.pe - row[7]) <= 5e-4 + 1e-3 * row[7]);
    CHECK(std::abs(n.ad) < 1e-9);
  }
}

TEST_CASE("Wilson-theta is bounded at dt/T = 100 for theta = 1.42 and grows at dt/T = 10 for theta = 1.2") {
  const double rho142 = accuracy(fem::WilsonTheta{}, 100).rho;
  const double rho120 = accuracy(fem::WilsonTheta{.theta = 1.2}, 10).rho;
  MESSAGE("spectral radius: theta 1.42 at dt/T = 100: ", rho142, ", theta 1.2 at dt/T = 10: ", rho120);
  CHECK(rho142 <= 1.0);
  CHECK(rho120 > 1.0);
  // The same in the time domain: 200 steps from u = 1.
  for (auto [theta, r] : {std::pair{1.42, 100.0}, std::pair{1.2, 10.0}}) {
    fem::Solver<S, fem::Q4<S>> s(oscillator(), fem::WilsonTheta{.theta = theta});
    const double k = s.structure().initial_stiffness().coeff(0, 0), m = s.structure().mass().coeff(0, 0);
    const double dt = r * 2 * std::numbers::pi * std::sqrt(m / k);
    VectorX u = VectorX::Zero(s.num_dofs());
    u[2] = 1;
    s.set_state(u, VectorX::Zero(s.num_dofs()));
    double peak = 0;
    for (int n = 0; n < 200; ++n) {
      s.step(dt, VectorX::Zero(s.num_dofs()));
      peak = std::max(peak, std::abs(s.displacement()[2]));
    }
    const double last = std::abs(s.displacement()[2]);
    MESSAGE("theta ", theta, ", dt/T = ", r, ": max |u| over 200 steps = ", peak, ", |u| at the end = ", last);
    // theta = 1.42: a transient (the start acceleration -omega² u0 times dt²) and
    // then decay; theta = 1.2: growth without bound.
    if (theta == 1.42) CHECK(last < 1e-6);
    else CHECK(last > 1e30);
  }
}
