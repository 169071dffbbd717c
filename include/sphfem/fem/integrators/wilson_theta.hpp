#pragma once
/// \file
/// Wilson-θ (paper eq. 8-11): linear acceleration over the extended step
/// `tau = theta dt`, equilibrium at `t + tau`, interpolated back to `t + dt`.
/// Unconditionally stable for linear systems when theta >= 1.37; it damps the
/// high modes (spectral radius 0.61 at dt/T = 1 for theta = 1.4).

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
};

}  // namespace sphfem::fem
