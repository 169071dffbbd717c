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
  /// Pressure at density `rho`, Pa (the bound form's formula; per-particle callers bind once).
  template <class T>
  [[nodiscard]] T pressure(T rho) const { return bind().pressure(rho); }
  /// Density at pressure `p` (inverse of `pressure`), kg/m³; needs p > -B.
  template <class T>
  [[nodiscard]] T density(T p) const {
    return static_cast<T>(rho0 * std::pow(1.0 + static_cast<double>(p) / b(), 1.0 / gamma));
  }
  /// Local sound speed `c0 (ρ/ρ₀)^((γ-1)/2)`, m/s (as `pressure`).
  template <class T>
  [[nodiscard]] T sound_speed(T rho) const { return bind().sound_speed(rho); }

  /// `pressure` and `sound_speed` with B and the two exponents' integer test done
  /// once: the fluid calls them for every particle, two or three times a step (a
  /// division for B and a run-time power loop per call cost the paper's fluid step
  /// about 4 % of its instructions). Same operations on the values, same bits.
  struct Bound {
    double rho0, c0, b, gamma, e;
    int np, nc;  // integer exponents of P and c² (-1: not a small integer, std::pow)
    /// Pressure at density `rho`, Pa.
    template <class T>
    [[nodiscard]] T pressure(T rho) const {
      return static_cast<T>(b) * (power(rho / static_cast<T>(rho0), np, gamma) - T(1));
    }
    /// Local sound speed, m/s (c² ∝ (ρ/ρ₀)^(γ-1)).
    template <class T>
    [[nodiscard]] T sound_speed(T rho) const {
      return static_cast<T>(c0) * std::sqrt(power(rho / static_cast<T>(rho0), nc, e));
    }
    /// Calls `f(eos)` with this EOS in its cheapest form and returns what f returns:
    /// for γ = 7 (water's usual exponent, the paper's) `Fixed<7, 6>`, else `*this`.
    /// For loops over particles, which then test the exponent once, not per call:
    /// out of line, each call's switch cost the fluid's packing and density-update
    /// loops more than the EOS itself, and inlined it grew them past the compiler's
    /// inlining limits (callgrind, 20 000-particle dam break). Same values, same bits.
    template <class F>
    decltype(auto) visit(F&& f) const {
      if (np == 7 && nc == 6) return f(Fixed<7, 6>{rho0, c0, b});
      return f(*this);
    }
  };
  /// The bound form with integer exponents fixed at compile time (P ∝ s^NP, c² ∝ s^NC,
  /// s = ρ/ρ₀): straight multiplications, no switch, small enough to inline anywhere.
  template <int NP, int NC>
  struct Fixed {
    double rho0, c0, b;
    /// Pressure at density `rho`, Pa.
    template <class T>
    [[nodiscard]] T pressure(T rho) const {
      return static_cast<T>(b) * (detail::int_pow(rho / static_cast<T>(rho0), NP) - T(1));
    }
    /// Local sound speed, m/s.
    template <class T>
    [[nodiscard]] T sound_speed(T rho) const {
      return static_cast<T>(c0) * std::sqrt(detail::int_pow(rho / static_cast<T>(rho0), NC));
    }
  };
  /// The bound form (see `Bound`); take it after the parameters are final.
  [[nodiscard]] Bound bind() const { return {rho0, c0, b(), gamma, gamma - 1.0, small_int(gamma), small_int(gamma - 1.0)}; }

 private:
  static int small_int(double e) {
    const int n = static_cast<int>(e);
    return static_cast<double>(n) == e && n >= 0 && n <= 16 ? n : -1;
  }
  // s^n by `detail::int_pow` with n a constant for the usual exponents (the loop
  // unrolls to the same multiplications), std::pow(s, e) when n < 0.
  template <class T>
  static T power(T s, int n, double e) {
    switch (n) {
      case 1: return detail::int_pow(s, 1);
      case 2: return detail::int_pow(s, 2);
      case 3: return detail::int_pow(s, 3);
      case 4: return detail::int_pow(s, 4);
      case 5: return detail::int_pow(s, 5);
      case 6: return detail::int_pow(s, 6);
      case 7: return detail::int_pow(s, 7);
      default: return n >= 0 ? detail::int_pow(s, n) : static_cast<T>(std::pow(static_cast<double>(s), e));
    }
  }
};

}  // namespace sphfem::sph
