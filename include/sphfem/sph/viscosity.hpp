#pragma once
/// \file
/// Artificial viscosity (paper eq. 5-7) and its absence.

#include <cmath>
#include <concepts>

#include <sphfem/core/error.hpp>

namespace sphfem::sph {

/// An artificial-viscosity policy: `enabled` says whether the pair loop computes Π_ij.
template <class V>
concept ArtificialViscosity = requires(const V& v) {
  { V::enabled } -> std::convertible_to<bool>;
  v.validate();
};

/// No artificial viscosity: compiles no viscosity code.
struct NoViscosity {
  static constexpr bool enabled = false;
  /// Nothing to check.
  void validate() const {}
};

/// Monaghan's viscosity `Π_ij = (-α c̄ μ + β μ²)/ρ̄` for approaching pairs,
/// `μ = h v_ij·x_ij/(|x_ij|² + η²)`, `η² = eta2_factor · h²`.
struct Monaghan {
  static constexpr bool enabled = true;
  double alpha = 1.0;          ///< linear coefficient α (>= 0)
  double beta = 0.2;           ///< quadratic coefficient β (>= 0)
  double eta2_factor = 0.001;  ///< η²/h² (> 0; keeps μ finite for close pairs)

  /// Throws `std::invalid_argument` unless α, β >= 0 and η²/h² > 0.
  void validate() const {
    require_non_negative(alpha, "sph::Monaghan", "alpha");
    require_non_negative(beta, "sph::Monaghan", "beta");
    require_positive(eta2_factor, "sph::Monaghan", "eta2_factor");
  }
};

}  // namespace sphfem::sph
