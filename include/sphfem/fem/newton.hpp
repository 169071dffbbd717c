#pragma once
/// \file
/// Newton–Raphson settings shared by the static and the dynamic solvers.

#include <sphfem/core/error.hpp>

namespace sphfem::fem {

/// Equilibrium iterations stop when both hold: the largest residual force is at
/// most `force_tol` times the largest of the external, internal (reactions
/// included, statics) and inertial forces, and the last correction is at most
/// `displacement_tol` times the largest displacement increment of the step (or
/// load increment), with a floor of 1e-15 x the mesh's diagonal. `full = true` refactorises the tangent at every iteration
/// (Newton–Raphson); `false` keeps the step's first tangent (modified Newton) and
/// switches to full Newton after `modified_iterations` iterations without convergence.
struct Newton {
  double force_tol = 1e-8;          ///< relative residual force (> 0)
  double displacement_tol = 1e-8;   ///< correction / step increment (> 0)
  int max_iterations = 40;          ///< give up (std::runtime_error) after this many (>= 1)
  /// After `max_iterations`, a dynamic step whose residual has stalled at most this
  /// many times `force_tol` (relative to the same force scale) is accepted and counted
  /// (`Solver::stalled_steps`): round-off in a strongly deformed, contact-loaded plate
  /// can keep the correction above `displacement_tol` although equilibrium holds to
  /// 1e-6. Anything larger fails. (>= 1)
  double stall_factor = 100;
  bool full = true;                 ///< refactorise every iteration
  int modified_iterations = 6;      ///< modified-Newton iterations before switching to full

  /// Throws `std::invalid_argument` on a bad setting.
  void validate() const {
    require_positive(force_tol, "fem::Newton", "force_tol");
    require_positive(displacement_tol, "fem::Newton", "displacement_tol");
    require(max_iterations >= 1, "fem::Newton", "max_iterations", "be >= 1", max_iterations);
    require(modified_iterations >= 1, "fem::Newton", "modified_iterations", "be >= 1", modified_iterations);
    require(stall_factor >= 1, "fem::Newton", "stall_factor", "be >= 1", stall_factor);
  }
};

}  // namespace sphfem::fem
