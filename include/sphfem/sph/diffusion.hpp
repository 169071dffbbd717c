#pragma once
/// \file
/// Density diffusion (δ-SPH, Molteni–Colagrossi form) and its absence (the default).

#include <concepts>

#include <sphfem/core/error.hpp>
#include <sphfem/core/lanes.hpp>

namespace sphfem::sph {

/// A density-diffusion policy: `enabled` says whether the density pass adds a
/// diffusive term `Σ_j ψ_ij m_j/ρ_j` to the continuity equation (ψ_ji = -ψ_ij);
/// `validate()` throws `std::invalid_argument` on bad parameters; `bind(h, c₀)` gives
/// `flux(ρ_i, ρ_j, f, r²)` = ψ_ij (kg/(m³ s)) for a pair with `∇_i W_ij = f x_ij` and
/// `|x_ij|² = r²`.
template <class Dd>
concept DensityDiffusion = requires(const Dd& d) {
  { Dd::enabled } -> std::convertible_to<bool>;
  d.validate();
} && (!Dd::enabled || requires(const Dd& d, double x) {
  { d.bind(1.0, 1.0).flux(x, x, x, x) } -> std::same_as<double>;
});

/// No density diffusion (the paper).
struct NoDiffusion {
  static constexpr bool enabled = false;
  /// Nothing to check.
  void validate() const {}
  /// Nothing to bind.
  template <class Scalar>
  [[nodiscard]] NoDiffusion bind(Scalar, Scalar) const { return {}; }
};

/// δ-SPH (Molteni & Colagrossi 2009):
/// `dρ_i/dt += 2δ h c₀ Σ_j (ρ_j - ρ_i) (x_ji·∇_i W_ij)/(|x_ij|² + η²) m_j/ρ_j`,
/// `η² = eta2_factor · h²`.
struct DeltaSph {
  static constexpr bool enabled = true;
  double delta = 0.1;          ///< δ, dimensionless (>= 0; 0.1 is usual)
  double eta2_factor = 0.001;  ///< η²/h² (> 0; keeps the flux finite for close pairs)

  /// Throws `std::invalid_argument` unless δ >= 0 and η²/h² > 0.
  void validate() const {
    require_non_negative(delta, "sph::DeltaSph", "delta");
    require_positive(eta2_factor, "sph::DeltaSph", "eta2_factor");
  }

  /// ψ_ij with 2δ h c₀ and η² in the loop's scalar type.
  template <class Scalar>
  struct Bound {
    Scalar coef, eta2;
    /// ψ_ij of one pair or of lanes of pairs (`core/lanes.hpp`; the same bits per lane).
    template <LanesOf<Scalar> T>
    [[nodiscard]] T flux(T rho_i, T rho_j, T f, T r2) const {
      return coef * (rho_j - rho_i) * (-f * r2) / (r2 + eta2);
    }
  };
  /// The flux at smoothing length h (m, > 0) and sound speed c₀ (m/s, > 0).
  template <class Scalar>
  [[nodiscard]] Bound<Scalar> bind(Scalar h, Scalar c0) const {
    return {Scalar(2) * static_cast<Scalar>(delta) * h * c0, static_cast<Scalar>(eta2_factor) * h * h};
  }
};

}  // namespace sphfem::sph
