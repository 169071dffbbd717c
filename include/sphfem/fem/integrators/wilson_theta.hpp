#pragma once
/// \file
/// Wilson-θ (paper eq. 8-11): linear acceleration over the extended step
/// `tau = theta dt`, equilibrium at `t + tau`, interpolated back to `t + dt`.
/// Unconditionally stable for linear systems when theta >= 1.37; it damps the
/// high modes (spectral radius 0.61 at dt/T = 1 for theta = 1.4). Below, the
/// spectral radius of the amplification matrix exceeds 1 beyond a critical ωΔt(θ),
/// computed here (`wilson_critical_omega_dt`).

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Core>

#include <sphfem/core/error.hpp>
#include <sphfem/fem/integrator.hpp>

namespace sphfem::fem {

/// Wilson-θ with extension factor `theta` (>= 1; 1.42 is Chopra's optimum, the paper's value).
struct WilsonTheta {
  static constexpr bool explicit_scheme = false;
  double theta = 1.42;  ///< time extension factor (>= 1)

  /// Throws `std::invalid_argument` when theta < 1.
  void validate() const {
    require(theta >= 1.0, "fem::WilsonTheta", "theta", "be >= 1", theta);
  }
  /// Coefficients for step `dt` (s): `K^ = K + 3/tau C + 6/tau² M`.
  [[nodiscard]] ImplicitCoefficients coefficients(double dt) const {
    const double tau = theta * dt;
    return {.theta = theta,
            .a_u = 6 / (tau * tau), .a_v = -6 / tau, .a_a = -2,
            .v_u = 3 / tau, .v_v = -2, .v_a = -tau / 2,
            .end_per_point = 1 / (theta * theta * theta)};
  }
  /// End-of-step state from the start state and the solution point's displacement
  /// and acceleration (eq. 11).
  template <class V>
  void finish(double dt, const V& u, const V& v, const V& a, const V& /*us*/, const V& as, V& u1, V& v1,
              V& a1) const {
    const V da = (as - a) / theta;
    u1 = u + dt * v + (dt * dt / 2) * a + (dt * dt / 6) * da;
    v1 = v + dt * a + (dt / 2) * da;
    a1 = a + da;
  }
  /// The critical ωΔt is `wilson_critical_omega_dt(theta)` (infinity for θ >= 1.366;
  /// a scan of the spectral radius over ωΔt in [1e-2, 1e6]). Accepts penalty walls
  /// (θ below 1.37 is conditionally stable there too, within the same limit).
  /// Throws `std::invalid_argument` unless theta is finite and >= 1.
  [[nodiscard]] StabilityFacts stability() const;
};

namespace detail {

/// The largest modulus of the eigenvalues of a real 3×3 matrix, from the roots of
/// its characteristic cubic: the real root of Cardano's or the trigonometric form,
/// polished by two Newton steps, and the modulus of a complex pair from the product
/// of the roots. Its error is round-off relative to the matrix's norm, as Eigen's
/// `EigenSolver`'s is (1.3e-14 over 20 000 random matrices, tests/stability), except
/// at a repeated eigenvalue with independent eigenvectors (a multiple of the identity),
/// which the cubic carries only to ε^(1/m) for multiplicity m; a Jordan block is at
/// round-off. Instantiating `EigenSolver` instead costs every unit that includes this
/// header about 7 s of g++ -O3 (7.8 s against 1.1 s for the header alone). Scale the
/// matrix to entries of order one for a radius near one to be accurate.
[[nodiscard]] inline double spectral_radius3(const Eigen::Matrix3d& A) {
  // λ³ + a λ² + b λ + c = 0.
  const double a = -A.trace();
  const double b = A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0) + A(0, 0) * A(2, 2) - A(0, 2) * A(2, 0) +
                   A(1, 1) * A(2, 2) - A(1, 2) * A(2, 1);
  const double c = -(A(0, 0) * (A(1, 1) * A(2, 2) - A(1, 2) * A(2, 1)) -
                     A(0, 1) * (A(1, 0) * A(2, 2) - A(1, 2) * A(2, 0)) +
                     A(0, 2) * (A(1, 0) * A(2, 1) - A(1, 1) * A(2, 0)));
  const auto polish = [&](double x) {
    for (int it = 0; it < 2; ++it) {
      const double f = ((x + a) * x + b) * x + c, df = (3 * x + 2 * a) * x + b;
      if (df == 0 || !std::isfinite(f / df)) break;
      x -= f / df;
    }
    return x;
  };
  // The depressed cubic t³ + P t + Q = 0, λ = t − a/3.
  const double P = b - a * a / 3, Q = 2 * a * a * a / 27 - a * b / 3 + c;
  const double D = Q * Q / 4 + P * P * P / 27;
  if (D > 0) {
    // One real root and a complex pair.
    const double u = std::cbrt(-Q / 2 - std::copysign(std::sqrt(D), Q));  // no cancellation
    const double v = u == 0 ? 0 : -P / (3 * u);
    const double r = polish(u + v - a / 3);
    // The pair's modulus² is the product of the roots over the real one (−c / r); from
    // Cardano's form where r is too small to divide by.
    const double re = -(u + v) / 2 - a / 3, im = std::sqrt(3.0) / 2 * (u - v);
    const double m2 = std::abs(r) > 1e-8 * (1 + std::abs(a)) ? -c / r : re * re + im * im;
    return std::max(std::abs(r), std::sqrt(std::max(m2, 0.0)));
  }
  // Three real roots (D <= 0, so P <= 0).
  if (P == 0) return std::abs(polish(-a / 3));
  const double m = 2 * std::sqrt(-P / 3);
  const double phi = std::acos(std::clamp(3 * Q / (P * m), -1.0, 1.0)) / 3;
  double rho = 0;
  for (int k = 0; k < 3; ++k)
    rho = std::max(rho, std::abs(polish(m * std::cos(phi - 2 * std::numbers::pi * k / 3) - a / 3)));
  return rho;
}

/// The linear, undamped Wilson-θ amplification matrix for `omega_dt` = ωΔt (>= 0)
/// in the state (u, Δt u̇, Δt² ü), whose entries stay of order one up to
/// ωΔt = 10⁶ (the matrix of (u, u̇, ü) is similar to it): column j is one step
/// from the unit scaled state e_j, scaled back.
[[nodiscard]] inline Eigen::Matrix3d wilson_amplification(double theta, double omega_dt) {
  const double dt = omega_dt, k = 1;  // ω = 1, so Δt = ωΔt
  const ImplicitCoefficients c = WilsonTheta{.theta = theta}.coefficients(dt);
  const double d = dt > 0 ? dt : 1;  // any d > 0 gives a similar matrix
  const double scale[3] = {1, d, d * d};
  Eigen::Matrix3d A;
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    s[j] = 1 / scale[j];
    const double u = s[0], v = s[1], a = s[2];
    const double du = -(k * u + c.a_v * v + c.a_a * a) / (k + c.a_u);
    const double as = c.a_u * du + c.a_v * v + c.a_a * a;
    const double da = (as - a) / theta;
    A.col(j) << u + dt * v + dt * dt / 2 * a + dt * dt / 6 * da, d * (v + dt * a + dt / 2 * da), d * d * (a + da);
  }
  return A;
}
}  // namespace detail

/// Spectral radius of the linear, undamped Wilson-θ amplification matrix for
/// `omega_dt` = ωΔt (>= 0), from its characteristic cubic
/// (`detail::wilson_amplification`, `detail::spectral_radius3`).
[[nodiscard]] inline double wilson_spectral_radius(double theta, double omega_dt) {
  return detail::spectral_radius3(detail::wilson_amplification(theta, omega_dt));
}

/// The critical ωΔt of linear Wilson-θ: the smallest ωΔt where the spectral radius
/// exceeds 1 (+1e-9); infinity when there is none up to ωΔt = 1e6 (θ >= 1.366).
/// Throws `std::invalid_argument` unless theta is finite and >= 1.
[[nodiscard]] inline double wilson_critical_omega_dt(double theta) {
  require(theta >= 1.0 && std::isfinite(theta), "fem::wilson_critical_omega_dt", "theta", "be finite and >= 1", theta);
  const double tol = 1 + 1e-9;
  double prev = 0;
  for (int k = 0; k <= 480; ++k) {
    const double w = std::pow(10.0, -2.0 + k * 8.0 / 480);
    if (wilson_spectral_radius(theta, w) > tol) {
      double lo = prev, hi = w;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (wilson_spectral_radius(theta, mid) > tol ? hi : lo) = mid;
      }
      return hi;
    }
    prev = w;
  }
  return std::numeric_limits<double>::infinity();
}

inline StabilityFacts WilsonTheta::stability() const {
  StabilityFacts f{.name = sphfem::detail::cat("Wilson-θ (θ = ", theta, ")"),
                   .critical_omega_dt = wilson_critical_omega_dt(theta),
                   .remedy = "use θ >= 1.37 (the paper's 1.42)",
                   .walls = {},
                   .added_mass_sensitive = true};
  f.stability = std::isfinite(f.critical_omega_dt)
                    ? sphfem::detail::cat("the Wilson-θ (θ = ", theta, " < 1.37) limit")
                    : sphfem::detail::cat("Wilson-θ with θ = ", theta, " >= 1.37 (unconditionally stable)");
  return f;
}

}  // namespace sphfem::fem
