#pragma once
/// \file
/// The paper's kernel: the M4 cubic B-spline, support 2h.

#include <numbers>

#include <sphfem/core/lanes.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::sph {

/// Cubic spline `W = σ(1 - 1.5q² + 0.75q³)` for `q < 1`, `σ/4 (2-q)³` for `1 ≤ q < 2`,
/// else 0, `q = r/h`; `σ = 10/(7πh²)` in 2-D, `1/(πh³)` in 3-D (METHOD.md §1).
///
/// `FlatCore` (`CubicSplineTC`): the derivative is held at its extreme, −σ/h, for
/// q < 2/3 (Thomas & Couchman 1992); W itself is unchanged. The spline's dW/dr falls
/// to 0 as r → 0, so two particles closer than 2h/3 push each other less the closer
/// they come; a particle near a mirror wall is such a pair with its own ghost, and the
/// fluid's bottom layer settles onto the wall plane (docs/physics.md, "The kernel's
/// core"). With the flat core the repulsion never weakens as a pair closes.
template <SpaceLike S, bool FlatCore = false>
struct CubicSpline {
  using Space = S;
  using Scalar = typename S::Scalar;
  /// Support radius in units of h.
  static constexpr Scalar support = 2;

  /// Normalisation σ(h), 1/m^D.
  [[nodiscard]] static constexpr Scalar sigma(Scalar h) {
    if constexpr (S::dim == 2) return Scalar(10) / (Scalar(7) * std::numbers::pi_v<Scalar> * h * h);
    else return Scalar(1) / (std::numbers::pi_v<Scalar> * h * h * h);
  }
  /// The kernel at one smoothing length: 1/h and σ(h) computed once (`bind`), so a
  /// pair loop evaluates no division for the kernel. Both pieces are evaluated and one
  /// is selected, so the pair loop has no unpredictable branch; the functions take one
  /// r or lanes of them (`core/lanes.hpp`), with the same bits per lane.
  struct Bound {
    Scalar ih, sig, sig_ih;  ///< 1/h (1/m), σ (1/m^D), σ/h (1/m^(D+1))
    /// W(r), 1/m^D.
    [[nodiscard]] Scalar value(Scalar r) const { return value<Scalar>(r); }
    /// W(r) lane by lane, 1/m^D.
    template <LanesOf<Scalar> T>
    [[nodiscard]] T value(T r) const {
      const T q = r * ih;
      const T t = Scalar(2) - q;
      const T inner = Scalar(1) - Scalar(1.5) * q * q + Scalar(0.75) * q * q * q;
      const T outer = Scalar(0.25) * t * t * t;
      const T w = select<T>(q < Scalar(1), inner, outer);
      return sig * select<T>(q < Scalar(2), w, T{});
    }
    /// dW/dr (r), 1/m^(D+1).
    [[nodiscard]] Scalar derivative(Scalar r) const { return derivative<Scalar>(r); }
    /// dW/dr lane by lane, 1/m^(D+1).
    template <LanesOf<Scalar> T>
    [[nodiscard]] T derivative(T r) const {
      const T q = r * ih;
      const T t = Scalar(2) - q;
      T inner = Scalar(-3) * q + Scalar(2.25) * q * q;
      if constexpr (FlatCore) inner = select<T>(q < Scalar(2) / Scalar(3), T{} - Scalar(1), inner);
      const T outer = Scalar(-0.75) * t * t;
      const T d = select<T>(q < Scalar(1), inner, outer);
      return sig_ih * select<T>(q < Scalar(2), d, T{});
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
};

/// The cubic spline with the Thomas–Couchman flat core (see `CubicSpline`).
template <SpaceLike S>
using CubicSplineTC = CubicSpline<S, true>;

}  // namespace sphfem::sph
