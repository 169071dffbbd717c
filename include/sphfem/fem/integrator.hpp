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
/// handled by the solver directly (central difference). Every scheme declares its
/// stability (`stability()`, a `StabilityFacts`), which the guards read instead of
/// recognising the scheme. Models: `WilsonTheta`, `Newmark`, `CentralDifference`
/// in `integrators/`.

#include <concepts>
#include <limits>
#include <string>

#include <Eigen/Core>

namespace sphfem::fem {

/// Coefficients of an implicit scheme for one step size (see the file comment).
struct ImplicitCoefficients {
  double theta = 1;        ///< solution point `t + theta dt`
  double a_u = 0, a_v = 0, a_a = 0;  ///< acceleration at the point
  double v_u = 0, v_v = 0, v_a = 0;  ///< velocity at the point
  double end_per_point = 1;  ///< `d u_{n+1} / d u_s` (1/theta³ for Wilson-θ)

  /// Writes or reads (`Ar::loading`) every field (sphfem/io/checkpoint.hpp).
  template <class Ar>
  void serialize(Ar& ar) {
    ar(theta, a_u, a_v, a_a, v_u, v_v, v_a, end_per_point);
  }
};

/// Whether a scheme accepts a structure with penalty walls (`Structure::set_walls`),
/// and otherwise the refusal `fem::Solver` throws through `require`:
/// `sphfem::fem::Solver: <parameter> must <rule> (got <got>)`. A stiff penalty
/// contact is far from resolved in time, so a scheme that does not damp the
/// unresolved modes (or whose stable step ignores the penalty) gains energy at it.
struct WallRule {
  bool accepted = true;   ///< the scheme may integrate a structure with walls
  std::string parameter{};  ///< what to change, as the refusal names it ("Newmark gamma with walls")
  std::string rule{};     ///< the rule it breaks, phrased for `require` ("be > 0.5 (...)")
  std::string got{};      ///< the offending value, as the refusal prints it
};

/// What a scheme declares about its stability for the linear undamped structure
/// (docs/stability.md), with its present parameters. Read by `fem::structure_limits`
/// (the step limit and its wording), the wall rule of `fem::Solver` and the advice
/// of `contact::CoupledMonitor`. Whether the scheme is explicit is `explicit_scheme`.
struct StabilityFacts {
  /// The scheme and its parameters as messages name it ("Wilson-θ (θ = 1.42)").
  std::string name{};
  /// Largest stable ωΔt (ω a natural angular frequency, rad/s; Δt the step, s), > 0;
  /// infinity: unconditionally stable.
  double critical_omega_dt = std::numeric_limits<double>::infinity();
  /// How messages state the stability. With a finite critical ωΔt, the limit's name
  /// ("the central-difference limit"), which `structure_limits` follows with
  /// " Ω/ω_max = Δt s"; otherwise the whole statement ("Newmark with 2β >= γ
  /// (unconditionally stable)").
  std::string stability{};
  /// What to change when Δt exceeds the limit, completed by " or Δt <= <limit> s"
  /// ("use Wilson-θ (θ >= 1.37)").
  std::string remedy{};
  /// Penalty walls (`Structure::set_walls`).
  WallRule walls{};
  /// docs/stability.md's impact sweep saw the scheme create energy once the water's
  /// added mass exceeds a few times the plate's mass (`contact::wilson_added_mass_edge`);
  /// the coupled monitor's advice then names the scheme and what to use instead.
  bool added_mass_sensitive = false;
};

/// A structural time integrator: `explicit_scheme`, `validate()`, `stability()`,
/// and for implicit schemes `coefficients(dt)` and `finish(...)` (the end-of-step
/// state from the solution point; see the file comment).
template <class T>
concept TimeIntegrator = requires(const T& t) {
  { T::explicit_scheme } -> std::convertible_to<bool>;
  t.validate();
  { t.stability() } -> std::same_as<StabilityFacts>;
} && (T::explicit_scheme || requires(const T& t, double dt, const Eigen::VectorXd& x, Eigen::VectorXd& y) {
  { t.coefficients(dt) } -> std::same_as<ImplicitCoefficients>;
  t.finish(dt, x, x, x, x, x, y, y, y);  // (dt, u, v, a, u_s, a_s) -> u₁, v₁, a₁
});

}  // namespace sphfem::fem
