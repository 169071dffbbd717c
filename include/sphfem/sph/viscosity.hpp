#pragma once
/// \file
/// Viscosity policies: Monaghan's artificial viscosity (paper eq. 5-7) and its
/// absence. A viscosity binds to h and c₀ once and gives the pair term Π_ij
/// (`sph/pair_terms.hpp`) and its explicit step limit.

#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>

#include <sphfem/core/error.hpp>
#include <sphfem/core/lanes.hpp>
#include <sphfem/sph/pair_terms.hpp>

namespace sphfem::sph {

/// A viscosity policy: `enabled` says whether the force pass computes a viscous term;
/// `validate()` throws `std::invalid_argument` on bad parameters; `bind(h, c₀)` gives
/// the bound term whose `term(PairState)` returns the `ViscousTerm` of a pair;
/// `step_limit(h, c₀)` is the explicit step it allows before the Courant number, s
/// (infinity for none).
template <class V>
concept ArtificialViscosity = requires(const V& v, double h, double c0) {
  { V::enabled } -> std::convertible_to<bool>;
  v.validate();
  { v.step_limit(h, c0) } -> std::convertible_to<double>;
} && (!V::enabled || requires(const V& v, const PairState<double, 2>& p) {
  { v.bind(1.0, 1.0).term(p) } -> std::same_as<ViscousTerm<double>>;
});

/// No viscosity: compiles no viscosity code.
struct NoViscosity {
  static constexpr bool enabled = false;
  /// Nothing to check.
  void validate() const {}
  /// Nothing to bind.
  template <class Scalar>
  [[nodiscard]] NoViscosity bind(Scalar, Scalar) const { return {}; }
  /// No viscous limit.
  [[nodiscard]] double step_limit(double, double) const { return std::numeric_limits<double>::infinity(); }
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

  /// Π_ij with h, α/2, β and η² in the loop's scalar type.
  template <class Scalar>
  struct Bound {
    Scalar h, alpha_half, beta, eta2;
    /// The term of one pair, or of lanes of pairs (`core/lanes.hpp`; the same bits per lane).
    template <LanesOf<Scalar> T, int D>
    [[nodiscard]] ViscousTerm<T> term(const PairState<T, D>& p) const {
      const T rho_sum = p.rho_i + p.rho_j;
      // One division for 1/(ρ_i+ρ_j) and 1/(r²+η²).
      const T e2 = p.r2() + eta2;
      const T inv = Scalar(1) / (rho_sum * e2);
      // Only approaching pairs (v_ij·x_ij < 0) feel the viscosity: μ = 0 otherwise.
      const T mu = h * lane_min<T>(p.vx(), T{}) * (inv * rho_sum);
      const T inv_rho_sum = inv * e2;
      return {(-alpha_half * (p.c_i + p.c_j) * mu + beta * mu * mu) * Scalar(2) * inv_rho_sum, inv_rho_sum};
    }
  };
  /// The term at smoothing length h (m, > 0); c₀ enters per pair through c_i, c_j.
  template <class Scalar>
  [[nodiscard]] Bound<Scalar> bind(Scalar h, Scalar) const {
    return {h, static_cast<Scalar>(alpha) / 2, static_cast<Scalar>(beta), static_cast<Scalar>(eta2_factor) * h * h};
  }
  /// `h/(α c₀)`, s: the explicit limit 0.125 h²/ν of the equivalent viscosity
  /// ν = α h c₀/8 (Morris et al. 1997); infinity for α = 0.
  [[nodiscard]] double step_limit(double h, double c0) const {
    return alpha > 0 ? h / (alpha * c0) : std::numeric_limits<double>::infinity();
  }
};

}  // namespace sphfem::sph
