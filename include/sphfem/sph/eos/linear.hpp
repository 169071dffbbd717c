#pragma once
/// \file
/// Linear (acoustic) equation of state.

#include <sphfem/core/error.hpp>
#include <sphfem/sph/eos.hpp>

namespace sphfem::sph {

/// Linear: `P = c₀²(ρ - ρ₀)`, constant sound speed `c₀`.
struct Linear {
  double rho0 = 1000.0;  ///< reference density, kg/m³ (> 0)
  double c0 = 0.0;       ///< sound speed, m/s (> 0)

  /// Throws `std::invalid_argument` unless rho0, c0 > 0.
  void validate() const {
    require_positive(rho0, "sph::Linear", "rho0");
    require_positive(c0, "sph::Linear", "c0");
  }
  /// Pressure at density `rho`, Pa.
  template <class T>
  [[nodiscard]] T pressure(T rho) const { return static_cast<T>(c0 * c0) * (rho - static_cast<T>(rho0)); }
  /// Density at pressure `p`, kg/m³.
  template <class T>
  [[nodiscard]] T density(T p) const { return static_cast<T>(rho0) + p / static_cast<T>(c0 * c0); }
  /// Sound speed, m/s (constant).
  template <class T>
  [[nodiscard]] T sound_speed(T) const { return static_cast<T>(c0); }
};

}  // namespace sphfem::sph
