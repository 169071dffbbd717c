#pragma once
/// \file
/// Tait's equation (paper eq. 3).

#include <cmath>

#include <sphfem/core/error.hpp>
#include <sphfem/sph/eos.hpp>

namespace sphfem::sph {

/// Tait: `P = B[(ρ/ρ₀)^γ - 1]`, `B = ρ₀c₀²/γ` (METHOD.md §1).
/// Integer γ (the paper's 7) is evaluated by multiplication, not `pow`.
struct Tait {
  double rho0 = 1000.0;  ///< reference density, kg/m³ (> 0)
  double c0 = 0.0;       ///< artificial sound speed, m/s (> 0; e.g. 10·√(2gH))
  double gamma = 7.0;    ///< polytropic exponent (>= 1)

  /// Throws `std::invalid_argument` unless rho0, c0 > 0 and gamma >= 1.
  void validate() const {
    require_positive(rho0, "sph::Tait", "rho0");
    require_positive(c0, "sph::Tait", "c0");
    require(std::isfinite(gamma) && gamma >= 1.0, "sph::Tait", "gamma", "be finite and >= 1", gamma);
  }
  /// Tait coefficient B, Pa.
  [[nodiscard]] double b() const { return rho0 * c0 * c0 / gamma; }
  /// Pressure at density `rho`, Pa.
  template <class T>
  [[nodiscard]] T pressure(T rho) const {
    return static_cast<T>(b()) * (ratio_pow(rho / static_cast<T>(rho0), gamma) - T(1));
  }
  /// Density at pressure `p` (inverse of `pressure`), kg/m³; needs p > -B.
  template <class T>
  [[nodiscard]] T density(T p) const {
    return static_cast<T>(rho0 * std::pow(1.0 + static_cast<double>(p) / b(), 1.0 / gamma));
  }
  /// Local sound speed `c0 (ρ/ρ₀)^((γ-1)/2)`, m/s.
  template <class T>
  [[nodiscard]] T sound_speed(T rho) const {
    const T s = rho / static_cast<T>(rho0);
    const double e = gamma - 1.0;  // c² ∝ s^(γ-1)
    return static_cast<T>(c0) * std::sqrt(ratio_pow(s, e));
  }

 private:
  template <class T>
  static T ratio_pow(T s, double e) {
    const int n = static_cast<int>(e);
    if (static_cast<double>(n) == e && n >= 0 && n <= 16) return detail::int_pow(s, n);
    return static_cast<T>(std::pow(static_cast<double>(s), e));
  }
};

}  // namespace sphfem::sph
