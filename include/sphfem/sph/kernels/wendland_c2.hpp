#pragma once
/// \file
/// Wendland C2 kernel, support 2h.

#include <algorithm>
#include <numbers>

#include <sphfem/core/lanes.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::sph {

/// Wendland C2 `W = σ (1 - q/2)⁴ (2q + 1)` for `q < 2`, `q = r/h`;
/// `σ = 7/(4πh²)` in 2-D, `21/(16πh³)` in 3-D.
template <SpaceLike S>
struct WendlandC2 {
  using Space = S;
  using Scalar = typename S::Scalar;
  /// Support radius in units of h.
  static constexpr Scalar support = 2;

  /// Normalisation σ(h), 1/m^D.
  [[nodiscard]] static constexpr Scalar sigma(Scalar h) {
    if constexpr (S::dim == 2) return Scalar(7) / (Scalar(4) * std::numbers::pi_v<Scalar> * h * h);
    else return Scalar(21) / (Scalar(16) * std::numbers::pi_v<Scalar> * h * h * h);
  }
  /// The kernel at one smoothing length: 1/h and σ(h) computed once (`bind`), so a
  /// pair loop evaluates no division for the kernel.
  struct Bound {
    Scalar ih, sig, d_coef;  ///< 1/h (1/m), σ (1/m^D), -5σ/h (1/m^(D+1))
    /// W(r), 1/m^D.
    [[nodiscard]] Scalar value(Scalar r) const { return value<Scalar>(r); }
    /// W(r) lane by lane (`core/lanes.hpp`), 1/m^D.
    template <LanesOf<Scalar> T>
    [[nodiscard]] T value(T r) const {
      const T q = r * ih;
      const T t = lane_max<T>(Scalar(1) - Scalar(0.5) * q, T{});
      const T t2 = t * t;
      return sig * t2 * t2 * (Scalar(2) * q + Scalar(1));
    }
    /// dW/dr (r) = -5σ q (1 - q/2)³ / h, 1/m^(D+1).
    [[nodiscard]] Scalar derivative(Scalar r) const { return derivative<Scalar>(r); }
    /// dW/dr lane by lane, 1/m^(D+1).
    template <LanesOf<Scalar> T>
    [[nodiscard]] T derivative(T r) const {
      const T q = r * ih;
      const T t = lane_max<T>(Scalar(1) - Scalar(0.5) * q, T{});
      return d_coef * q * t * t * t;
    }
  };
  /// The kernel at smoothing length h (> 0, m).
  [[nodiscard]] Bound bind(Scalar h) const {
    const Scalar ih = Scalar(1) / h, sig = sigma(h);
    return {ih, sig, Scalar(-5) * sig * ih};
  }
  /// W(r, h), 1/m^D.
  [[nodiscard]] Scalar value(Scalar r, Scalar h) const { return bind(h).value(r); }
  /// dW/dr (r, h), 1/m^(D+1).
  [[nodiscard]] Scalar derivative(Scalar r, Scalar h) const { return bind(h).derivative(r); }
};

}  // namespace sphfem::sph
