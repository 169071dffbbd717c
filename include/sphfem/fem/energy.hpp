#pragma once
/// \file
/// Energy bookkeeping of a structural run (the paper's Fig. 13-14).

namespace sphfem::fem {

/// Energies of the committed state, J. `external_work` and `dissipated` are
/// accumulated over the run with the trapezoidal rule on each step,
/// `dW = du . (f_n + f_{n+1})/2`, `dD = du . C (v_n + v_{n+1})/2`; the `step_`
/// values are the last step's increments ("energy transferred per step").
/// For Newmark average acceleration on a linear structure
/// `kinetic + strain + dissipated - external_work` is constant to round-off.
struct Energy {
  double kinetic = 0;             ///< `v . M v / 2`
  double strain = 0;              ///< St Venant–Kirchhoff strain energy
  double dissipated = 0;          ///< damping work since the start
  double external_work = 0;       ///< work of the external loads since the start
  double step_external_work = 0;  ///< external work of the last step
  double step_dissipated = 0;     ///< damping work of the last step
};

}  // namespace sphfem::fem
