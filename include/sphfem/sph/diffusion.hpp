#pragma once
/// \file
/// Density diffusion (δ-SPH, Molteni–Colagrossi form) and its absence (the default).

#include <concepts>

#include <sphfem/core/error.hpp>

namespace sphfem::sph {

/// A density-diffusion policy: `enabled` says whether the pair loop adds a diffusive
/// term to the continuity equation.
template <class Dd>
concept DensityDiffusion = requires(const Dd& d) {
  { Dd::enabled } -> std::convertible_to<bool>;
  d.validate();
};

/// No density diffusion (the paper).
struct NoDiffusion {
  static constexpr bool enabled = false;
  /// Nothing to check.
  void validate() const {}
};

/// δ-SPH (Molteni & Colagrossi 2009):
/// `dρ_i/dt += 2δ h c₀ Σ_j (ρ_j - ρ_i) (x_ji·∇_i W_ij)/(|x_ij|² + η²) m_j/ρ_j`.
struct DeltaSph {
  static constexpr bool enabled = true;
  double delta = 0.1;  ///< δ, dimensionless (>= 0; 0.1 is usual)

  /// Throws `std::invalid_argument` unless δ >= 0.
  void validate() const { require_non_negative(delta, "sph::DeltaSph", "delta"); }
};

}  // namespace sphfem::sph
