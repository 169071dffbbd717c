#pragma once
/// \file
/// XSPH velocity correction (paper eq. 4, sign fixed by METHOD.md) and its absence.

#include <concepts>

#include <sphfem/core/error.hpp>
#include <sphfem/core/lanes.hpp>

namespace sphfem::sph {

/// An XSPH policy: `enabled` says whether the force pass computes the correction
/// `δv_i = scale · Σ_j m_j w_ij v_ji`; `validate()` throws `std::invalid_argument` on
/// bad parameters; `bind(h, c₀)` gives `scale` and the symmetric pair weight
/// `weight(W_ij, ρ_i, ρ_j)` (or `weight_from(W_ij, 1/(ρ_i+ρ_j))` where a viscosity
/// computed that reciprocal already).
template <class X>
concept XsphPolicy = requires(const X& x) {
  { X::enabled } -> std::convertible_to<bool>;
  x.validate();
} && (!X::enabled || requires(const X& x, double w) {
  { x.bind(1.0, 1.0).scale } -> std::convertible_to<double>;
  { x.bind(1.0, 1.0).weight(w, w, w) } -> std::same_as<double>;
  { x.bind(1.0, 1.0).weight_from(w, w) } -> std::same_as<double>;
});

/// No XSPH: particles move with their own velocity; no correction array is kept.
struct NoXsph {
  static constexpr bool enabled = false;
  /// Nothing to check.
  void validate() const {}
  /// Nothing to bind.
  template <class Scalar>
  [[nodiscard]] NoXsph bind(Scalar, Scalar) const { return {}; }
};

/// XSPH: `dx_i/dt = v_i - ε Σ_j m_j (v_ij/ρ̄_ij) W_ij` (moves particles with the mean
/// velocity of their neighbours).
struct XSPH {
  static constexpr bool enabled = true;
  double eps = 0.05;  ///< ε, dimensionless (0 <= ε <= 1)

  /// Throws `std::invalid_argument` unless 0 <= ε <= 1.
  void validate() const {
    require(eps >= 0.0 && eps <= 1.0, "sph::XSPH", "eps", "lie in [0, 1]", eps);
  }

  /// `ε/ρ̄_ij = 2ε/(ρ_i+ρ_j)`, split as `scale = 2ε` and `w_ij = W_ij/(ρ_i+ρ_j)`; the
  /// weights of one pair or of lanes of pairs (`core/lanes.hpp`).
  template <class Scalar>
  struct Bound {
    Scalar scale;
    /// `W_ij/(ρ_i+ρ_j)`, m³/kg × 1/m^D.
    template <LanesOf<Scalar> T>
    [[nodiscard]] T weight(T w, T rho_i, T rho_j) const { return w / (rho_i + rho_j); }
    /// `W_ij · inv_rho_sum` with `inv_rho_sum = 1/(ρ_i+ρ_j)`.
    template <LanesOf<Scalar> T>
    [[nodiscard]] T weight_from(T w, T inv_rho_sum) const { return w * inv_rho_sum; }
  };
  /// The correction's constants (neither h nor c₀ enters).
  template <class Scalar>
  [[nodiscard]] Bound<Scalar> bind(Scalar, Scalar) const { return {static_cast<Scalar>(eps) * 2}; }
};

}  // namespace sphfem::sph
