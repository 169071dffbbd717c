#pragma once
/// \file
/// Rayleigh damping `C = alpha0 M + alpha1 K` (paper eq. 12-14), given directly
/// or from one damping ratio at two modes. On a linear structure `K = K0`. On a
/// geometrically nonlinear one `K` is the material tangent `∫ B(u)ᵀ C B(u) dV`
/// at the start of each step (frozen over the step): it damps the
/// Green–Lagrange strain rate, so a rigid rotation is not damped (with `K0` a
/// plate bent through 0.5 rad creeps as if overdamped), and it is positive
/// semi-definite, so the dissipation is >= 0.

#include <cstddef>
#include <vector>

#include <sphfem/core/error.hpp>
#include <sphfem/fem/damping.hpp>

namespace sphfem::fem {

/// Rayleigh coefficients giving the damping ratio `zeta` (>= 0) at the angular
/// frequencies `wi`, `wj` (rad/s, >= 0, not both 0): `alpha0 = 2 zeta wi wj/(wi + wj)`,
/// `alpha1 = 2 zeta/(wi + wj)` (paper eq. 12-14). Throws `std::invalid_argument` otherwise.
[[nodiscard]] inline RayleighCoefficients rayleigh_from_ratio(double zeta, double wi, double wj) {
  require_non_negative(zeta, "fem::rayleigh_from_ratio", "zeta");
  require_non_negative(wi, "fem::rayleigh_from_ratio", "wi");
  require_non_negative(wj, "fem::rayleigh_from_ratio", "wj");
  require(wi + wj > 0, "fem::rayleigh_from_ratio", "wi + wj", "be > 0", wi + wj);
  return {2 * zeta * wi * wj / (wi + wj), 2 * zeta / (wi + wj)};
}

/// Rayleigh damping with given coefficients `alpha0` (1/s) and `alpha1` (s), both >= 0;
/// or, with `groups`, a pair per material group of the structure
/// (`Structure::element_group`): `C = Σ_g (α0_g M_g + α1_g K_g)`, for plates of
/// different materials damped each its own way.
struct Rayleigh {
  static constexpr bool active = true;
  double alpha0 = 0;  ///< mass-proportional coefficient, 1/s (>= 0; unused with `groups`)
  double alpha1 = 0;  ///< stiffness-proportional coefficient, s (>= 0; unused with `groups`)
  std::vector<RayleighCoefficients> groups{};  ///< empty, or one pair per material group (each >= 0)

  /// Throws `std::invalid_argument` on a negative or non-finite coefficient.
  void validate() const {
    require_non_negative(alpha0, "fem::Rayleigh", "alpha0");
    require_non_negative(alpha1, "fem::Rayleigh", "alpha1");
    for (std::size_t g = 0; g < groups.size(); ++g) {
      require_non_negative(groups[g].alpha0, "fem::Rayleigh", sphfem::detail::cat("groups[", g, "].alpha0"));
      require_non_negative(groups[g].alpha1, "fem::Rayleigh", sphfem::detail::cat("groups[", g, "].alpha1"));
    }
  }
  /// The given coefficients.
  template <class Omega>
  [[nodiscard]] RayleighCoefficients coefficients(Omega&& /*omega*/) const { return {alpha0, alpha1}; }
};

/// The per-group coefficients of `Rayleigh` (see `group_coefficients` in damping.hpp).
[[nodiscard]] inline const std::vector<RayleighCoefficients>& group_coefficients(const Rayleigh& r) { return r.groups; }

/// Rayleigh damping with ratio `zeta` at modes `mode_i` and `mode_j` (1-based,
/// paper: 1 and 2), coefficients by `rayleigh_from_ratio`.
struct RayleighModal {
  static constexpr bool active = true;
  double zeta = 0;  ///< damping ratio at both modes (>= 0; 0.12 = 12 %)
  int mode_i = 1;   ///< first mode (>= 1)
  int mode_j = 2;   ///< second mode (> mode_i)

  /// Throws `std::invalid_argument` on zeta < 0 or bad mode numbers.
  void validate() const {
    require_non_negative(zeta, "fem::RayleighModal", "zeta");
    require(mode_i >= 1, "fem::RayleighModal", "mode_i", "be >= 1", mode_i);
    require(mode_j > mode_i, "fem::RayleighModal", "mode_j", "be > mode_i", mode_j);
  }
  /// Coefficients from the natural angular frequencies `omega(k)` (rad/s).
  template <class Omega>
  [[nodiscard]] RayleighCoefficients coefficients(Omega&& omega) const {
    return rayleigh_from_ratio(zeta, omega(mode_i), omega(mode_j));
  }
};

}  // namespace sphfem::fem
