#pragma once
/// \file
/// The structural time-integrator family. An implicit scheme solves the
/// equation of motion at one "solution point" `t + theta dt` per step, where the
/// acceleration and velocity are linear in the displacement increment
/// `du = u_s - u_n`:
///   `a_s = a_u du + a_v v_n + a_a a_n`,   `v_s = v_u du + v_v v_n + v_a a_n`,
/// so the effective stiffness is `K^ = K_T + v_u C + a_u M`, and the load at the
/// point is `f_n + theta (f_{n+1} - f_n)`; `finish` maps the solution point back
/// to the end of the step. An explicit scheme (`explicit_scheme = true`) is
/// handled by the solver directly (central difference). Models: `WilsonTheta`,
/// `Newmark`, `CentralDifference` in `integrators/`.

#include <concepts>

namespace sphfem::fem {

/// Coefficients of an implicit scheme for one step size (see the file comment).
struct ImplicitCoefficients {
  double theta = 1;        ///< solution point `t + theta dt`
  double a_u = 0, a_v = 0, a_a = 0;  ///< acceleration at the point
  double v_u = 0, v_v = 0, v_a = 0;  ///< velocity at the point
  double end_per_point = 1;  ///< `d u_{n+1} / d u_s` (1/theta³ for Wilson-θ)
};

/// A structural time integrator: `explicit_scheme`, `validate()`, and for
/// implicit schemes `coefficients(dt)`.
template <class T>
concept TimeIntegrator = requires(const T& t, double dt) {
  { T::explicit_scheme } -> std::convertible_to<bool>;
  t.validate();
} && (T::explicit_scheme || requires(const T& t, double dt) {
  { t.coefficients(dt) } -> std::same_as<ImplicitCoefficients>;
});

}  // namespace sphfem::fem
