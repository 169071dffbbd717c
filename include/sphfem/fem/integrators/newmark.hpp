#pragma once
/// \file
/// Newmark-β; the default (beta = 1/4, gamma = 1/2) is the average-acceleration
/// (trapezoidal) rule: unconditionally stable, no amplitude decay, energy
/// conserving for linear systems, second order.

#include <sphfem/core/error.hpp>
#include <sphfem/fem/integrator.hpp>

namespace sphfem::fem {

/// Newmark-β with parameters `beta` (> 0) and `gamma` (>= 1/2).
struct Newmark {
  static constexpr bool explicit_scheme = false;
  double beta = 0.25;   ///< displacement weight (> 0; 1/4 = average acceleration)
  double gamma = 0.5;   ///< velocity weight (>= 1/2)

  /// Throws `std::invalid_argument` on beta <= 0 or gamma < 1/2.
  void validate() const {
    require_positive(beta, "fem::Newmark", "beta");
    require(gamma >= 0.5, "fem::Newmark", "gamma", "be >= 0.5", gamma);
  }
  /// Coefficients for step `dt` (s): `K^ = K + gamma/(beta dt) C + 1/(beta dt²) M`.
  [[nodiscard]] ImplicitCoefficients coefficients(double dt) const {
    return {.theta = 1,
            .a_u = 1 / (beta * dt * dt), .a_v = -1 / (beta * dt), .a_a = -(1 / (2 * beta) - 1),
            .v_u = gamma / (beta * dt), .v_v = -(gamma / beta - 1), .v_a = -dt * (gamma / (2 * beta) - 1),
            .end_per_point = 1};
  }
  /// The solution point is the end of the step.
  template <class V>
  void finish(double dt, const V& u, const V& v, const V& a, const V& us, const V& as, V& u1, V& v1,
              V& a1) const {
    const ImplicitCoefficients c = coefficients(dt);
    u1 = us;
    v1 = c.v_u * (us - u) + c.v_v * v + c.v_a * a;
    a1 = as;
  }
};

}  // namespace sphfem::fem
