#pragma once
/// \file
/// XSPH velocity correction (paper eq. 4, sign fixed by METHOD.md) and its absence.

#include <concepts>

#include <sphfem/core/error.hpp>

namespace sphfem::sph {

/// An XSPH policy: `enabled` says whether the pair loop computes the correction.
template <class X>
concept XsphPolicy = requires(const X& x) {
  { X::enabled } -> std::convertible_to<bool>;
  x.validate();
};

/// No XSPH: particles move with their own velocity; no correction array is kept.
struct NoXsph {
  static constexpr bool enabled = false;
  /// Nothing to check.
  void validate() const {}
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
};

}  // namespace sphfem::sph
