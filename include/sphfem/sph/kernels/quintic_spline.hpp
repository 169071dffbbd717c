#pragma once
/// \file
/// Quintic (M6) spline kernel, support 3h.

#include <numbers>

#include <sphfem/core/lanes.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::sph {

/// Quintic spline `W = σ[(3-q)⁵ - 6(2-q)⁵ + 15(1-q)⁵]` (each term only while its
/// bracket is positive), `q = r/h`; `σ = 7/(478πh²)` in 2-D, `1/(120πh³)` in 3-D.
template <SpaceLike S>
struct QuinticSpline {
  using Space = S;
  using Scalar = typename S::Scalar;
  /// Support radius in units of h.
  static constexpr Scalar support = 3;

  /// Normalisation σ(h), 1/m^D.
  [[nodiscard]] static constexpr Scalar sigma(Scalar h) {
    if constexpr (S::dim == 2) return Scalar(7) / (Scalar(478) * std::numbers::pi_v<Scalar> * h * h);
    else return Scalar(1) / (Scalar(120) * std::numbers::pi_v<Scalar> * h * h * h);
  }
  /// The kernel at one smoothing length: 1/h and σ(h) computed once (`bind`), so a
  /// pair loop evaluates no division for the kernel. The functions take one r or lanes
  /// of them (`core/lanes.hpp`), with the same bits per lane.
  struct Bound {
    Scalar ih, sig, sig_ih;  ///< 1/h (1/m), σ (1/m^D), σ/h (1/m^(D+1))
    /// W(r), 1/m^D.
    [[nodiscard]] Scalar value(Scalar r) const { return value<Scalar>(r); }
    /// W(r) lane by lane, 1/m^D.
    template <LanesOf<Scalar> T>
    [[nodiscard]] T value(T r) const {
      const T q = r * ih;
      return sig * (pow5(pos(Scalar(3) - q)) - Scalar(6) * pow5(pos(Scalar(2) - q)) + Scalar(15) * pow5(pos(Scalar(1) - q)));
    }
    /// dW/dr (r), 1/m^(D+1).
    [[nodiscard]] Scalar derivative(Scalar r) const { return derivative<Scalar>(r); }
    /// dW/dr lane by lane, 1/m^(D+1).
    template <LanesOf<Scalar> T>
    [[nodiscard]] T derivative(T r) const {
      const T q = r * ih;
      return sig_ih * (Scalar(-5) * pow4(pos(Scalar(3) - q)) + Scalar(30) * pow4(pos(Scalar(2) - q)) - Scalar(75) * pow4(pos(Scalar(1) - q)));
    }
  };
  /// The kernel at smoothing length h (> 0, m).
  [[nodiscard]] Bound bind(Scalar h) const {
    const Scalar ih = Scalar(1) / h, sig = sigma(h);
    return {ih, sig, sig * ih};
  }
  /// W(r, h), 1/m^D.
  [[nodiscard]] Scalar value(Scalar r, Scalar h) const { return bind(h).value(r); }
  /// dW/dr (r, h), 1/m^(D+1).
  [[nodiscard]] Scalar derivative(Scalar r, Scalar h) const { return bind(h).derivative(r); }

 private:
  template <class T>
  static T pos(T t) { return select<T>(t > Scalar(0), t, T{}); }
  template <class T>
  static T pow4(T t) { const T t2 = t * t; return t2 * t2; }
  template <class T>
  static T pow5(T t) { return pow4(t) * t; }
};

}  // namespace sphfem::sph
