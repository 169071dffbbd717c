#pragma once
/// \file
/// Energy bookkeeping of a structural run (the paper's Fig. 13-14).

namespace sphfem::fem {

/// Energies of the committed state, J. `external_work`, `dissipated` and
/// `algorithmic` are accumulated over the run, each step with the trapezoidal
/// rule on the step's two committed states (n, n+1):
///
///     dW = Δu · (f_n + f_{n+1})/2                  external loads
///     dD = Δu · C (v_n + v_{n+1})/2                Rayleigh damping
///     dA = Δu · M (a_n + a_{n+1})/2 + Δu · (r_n + r_{n+1})/2 − ΔKE
///
/// with r = f − M a − C v − f_int(u) the out-of-balance force of a committed state.
/// Since f = M a + C v + f_int + r at both ends, dW = dD + dA + ΔKE + Δu · (f_int,n +
/// f_int,n+1)/2: dA is the work the integrator's own approximations absorb, its
/// algorithmic dissipation. An integrator that meets the equation of motion at the
/// step's ends (r = 0) with trapezoidal kinematics (Newmark γ = 1/2, β = 1/4) has
/// dA = 0; Wilson-θ, which meets it at t + θΔt with linear-acceleration kinematics,
/// and Newmark γ > 1/2 do not. What the terms leave, `residual()`, is the trapezoidal
/// rule's error on the internal force's work, `Δu · (f_int,n + f_int,n+1)/2 − Δ strain`
/// (plus any load the solve used but the work did not book): zero to round-off on a
/// linear structure, O(Δu³) per step on a nonlinear one.
struct Energy {
  double kinetic = 0;             ///< `v . M v / 2`
  double strain = 0;              ///< St Venant–Kirchhoff strain energy
  double dissipated = 0;          ///< damping work since the start
  double algorithmic = 0;         ///< the integrator's own dissipation since the start (> 0: removed)
  double external_work = 0;       ///< work of the external loads since the start
  double initial = 0;             ///< kinetic + strain at the start (construction or the last `set_state`)
  double step_external_work = 0;  ///< external work of the last step
  double step_dissipated = 0;     ///< damping work of the last step
  double step_algorithmic = 0;    ///< algorithmic dissipation of the last step

  /// Writes or reads (`Ar::loading`) every field (sphfem/io/checkpoint.hpp).
  template <class Ar>
  void serialize(Ar& ar) {
    ar(kinetic, strain, dissipated, algorithmic, external_work, initial, step_external_work, step_dissipated,
       step_algorithmic);
  }

  /// What the balance leaves: work − (kinetic + strain − initial) − dissipated − algorithmic, J.
  [[nodiscard]] double residual() const { return external_work - (kinetic + strain - initial) - dissipated - algorithmic; }
};

}  // namespace sphfem::fem
