#pragma once
/// \file
/// Stability guards for the coupled run (docs/stability.md): the penetration
/// monitor (a particle deeper than a fraction of dx inside the structure after a
/// step stops the run with advice) and the added-mass ratio of a light plate
/// against the water it moves.
///
/// Added mass. A plate of density ρ_s and thickness t that moves water of density
/// ρ_f over a length scale L (the smaller of the water depth over it and its wetted
/// span/π, the decay length of its first mode's pressure field) carries the added
/// mass ρ_f L per unit area. Staggered (explicit) couplings become unstable, for
/// any Δt, once `ρ_f L/(ρ_s t)` exceeds a constant of order one (Causin, Gerbeau &
/// Nobile 2005). The paper's contact solve (eq. 22) takes the structure's effective
/// stiffness and the particles' inertia 2m/Δt² together in one Schur complement, so
/// the force is implicit in both sides; the measured edge is in docs/stability.md.

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <sphfem/core/error.hpp>
#include <sphfem/core/guard.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::contact {

/// Parameters of the penetration monitor.
struct PenetrationParams {
  double max_fraction = 0.5;  ///< largest allowed depth inside the structure, in dx (> 0)
  /// Throws `std::invalid_argument` unless max_fraction > 0.
  void validate() const { require_positive(max_fraction, "contact::PenetrationParams", "max_fraction"); }
};

/// Checks one coupled step's record (`CoupledStepRecord`: `step`, `time`, `dt`,
/// `max_penetration`, `particles_inside`, `converged`) against the penetration
/// limit `max_fraction · dx` (dx > 0, m). `speed` (m/s, optional, >= 0) is the
/// largest particle speed, quoted as |v|Δt/dx. Throws `std::runtime_error` naming
/// step, time, depth and what to change.
template <class Record>
void check_penetration(const Record& r, double dx, PenetrationParams params = {}, double speed = -1) {
  params.validate();
  require_positive(dx, "contact::check_penetration", "dx");
  const double depth = static_cast<double>(r.max_penetration);
  if (!(depth <= params.max_fraction * dx)) {
    const std::string travel =
        speed >= 0 ? sphfem::detail::cat(" (a particle travels |v|Δt = ", speed * r.dt / dx, " dx per step)") : std::string();
    run_failure("contact::check_penetration", r.step, r.time,
                sphfem::detail::cat("a particle is ", depth / dx, " dx inside the structure, beyond the limit ",
                                    params.max_fraction, " dx (", r.particles_inside, " particles inside",
                                    r.converged ? "" : ", the contact solve did not converge", "); Δt = ", r.dt, " s",
                                    travel,
                                    ": reduce Δt, raise ContactParams::max_passes, or make the plate's elements "
                                    "no longer than about 2 dx"));
  }
}

/// Added mass of a plate against the water it moves (see the file comment).
struct AddedMass {
  double structure_mass = 0;  ///< ρ_s t, kg/m²
  double added_mass = 0;      ///< ρ_f L, kg/m²
  /// ρ_f L / (ρ_s t).
  [[nodiscard]] double ratio() const { return added_mass / structure_mass; }
};

/// The added-mass ratio of a plate of density `rho_structure` (kg/m³) and thickness
/// `thickness` (m) under water of density `rho_fluid` (kg/m³) over the length scale
/// `length` (m). Throws `std::invalid_argument` unless all are > 0.
[[nodiscard]] inline AddedMass added_mass(double rho_fluid, double length, double rho_structure, double thickness) {
  require_positive(rho_fluid, "contact::added_mass", "rho_fluid");
  require_positive(length, "contact::added_mass", "length");
  require_positive(rho_structure, "contact::added_mass", "rho_structure");
  require_positive(thickness, "contact::added_mass", "thickness");
  return {rho_structure * thickness, rho_fluid * length};
}

/// Refuses (std::invalid_argument) an added-mass ratio above `limit` (> 0; the
/// measured edge of docs/stability.md) unless `override == Override::allow`.
inline void check_added_mass(const AddedMass& m, double limit, Override override = Override::refuse) {
  require_positive(limit, "contact::check_added_mass", "limit");
  if (m.ratio() > limit && override == Override::refuse)
    throw std::invalid_argument(sphfem::detail::cat(
        "sphfem::contact::check_added_mass: added-mass ratio ρ_f L/(ρ_s t) must be <= ", limit, " (got ", m.ratio(),
        " = ", m.added_mass, " kg/m² of water against ", m.structure_mass,
        " kg/m² of plate): the plate is too light for the water it moves; use a smaller Δt with more contact "
        "passes, a heavier or thicker plate, or pass Override::allow to run anyway"));
}

}  // namespace sphfem::contact
