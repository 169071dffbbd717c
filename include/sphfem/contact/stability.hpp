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
///
/// Energy. `CoupledMonitor` checks, after each coupled step, that the total
/// mechanical energy of fluid and structure has not grown beyond what the loads
/// put in. The coupling forces are internal to the pair (the work the fluid does
/// on the plate is the plate's transferred energy), so the budget is
///
///     E_f − W_g + K_s + U_s + D_s − W_load  ≤  E(0) + tolerance · scale,
///
/// E_f the fluid's kinetic + gravitational + Tait compression energy, W_g what a
/// changing gravity put into the fluid (`sph::Fluid::gravity_work`: the frame of a
/// moving tank), K_s, U_s
/// the plate's kinetic and strain energy, D_s its damping work, W_load the work
/// of the structure's other loads (gravity, point loads) and `scale` the energy
/// the fluid can release plus the plate's initial energy. SPH viscosity only
/// removes energy, so growth means the step created it.

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <sphfem/core/error.hpp>
#include <sphfem/core/guard.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/sph/stability.hpp>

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

/// Parameters of the coupled energy monitor.
struct CoupledMonitorParams {
  double energy_tolerance = 0.05;  ///< allowed growth of the total energy, fraction of the energy scale (> 0)
  int every = 1;                   ///< check every `every` steps (>= 1)
  /// The scene's added-mass ratio ρ_f L/(ρ_s t) (`added_mass(...).ratio()`), quoted
  /// in the advice; < 0: not known.
  double added_mass_ratio = -1;
  /// Throws `std::invalid_argument` on a value outside its range.
  void validate() const {
    require_positive(energy_tolerance, "contact::CoupledMonitorParams", "energy_tolerance");
    require(every >= 1, "contact::CoupledMonitorParams", "every", "be >= 1", every);
  }
};

/// The smallest added-mass ratio ρ_f L/(ρ_s t) at which Wilson-θ (θ = 1.37…2)
/// let an impact create more than 5 % of the releasable energy in docs/stability.md's
/// sweep (edges 4.1–21 over C = 0.1…1 and 1–3 m/s; runaway growth from 50–100;
/// Newmark's average acceleration: edges 10 to beyond 2000).
inline constexpr double wilson_added_mass_edge = 4.0;

/// Watches the total energy of a `CoupledSystem` (see the file comment) and stops
/// a run whose energy grows beyond the budget with a `std::runtime_error` that
/// names step, time, the energies and what to change (with the added-mass advice
/// of an integrator that declares `StabilityFacts::added_mass_sensitive`). Holds no
/// reference.
template <class System>
class CoupledMonitor {
 public:
  /// Records the initial energy of `system`. Throws `std::invalid_argument` on bad params.
  explicit CoupledMonitor(System& system, CoupledMonitorParams params = {}) : params_(params) {
    params_.validate();
    const auto es = system.structure().energy();
    w0_ = es.external_work - system.transferred_energy();
    e0_ = total_energy(system);
    using sph::releasable_energy;  // and, by argument-dependent lookup, a distributed fluid's (sphfem/mpi)
    scale_ = releasable_energy(system.fluid()) + std::abs(es.kinetic + es.strain);
  }

  /// The monitored total energy of the present state, J (2-D: per m of depth).
  [[nodiscard]] double total_energy(System& system) const {
    const auto es = system.structure().energy();
    const double load_work = es.external_work - system.transferred_energy() - w0_;
    using sph::fluid_energy;  // and, by argument-dependent lookup, a distributed fluid's (sphfem/mpi)
    return fluid_energy(system.fluid()).total() - system.fluid().gravity_work() + es.kinetic + es.strain +
           es.dissipated - load_work;
  }

  /// Checks the state after the step `record` (every `params.every` calls).
  template <class Record>
  void check(System& system, const Record& record) {
    if (++calls_ % params_.every != 0) return;
    const double now = total_energy(system);
    const double excess = (now - e0_) / scale_;
    max_excess_ = std::max(max_excess_, excess);
    if (!std::isfinite(now)) fail(system, record, "the coupled energy is not finite");
    // The structure on its own: what it holds and dissipated beyond the work done on it
    // (fem::Energy: −(residual + algorithmic)). A fluid that pumps the structure is
    // caught by the total above; this catches a structure that makes energy itself.
    const auto es = system.structure().energy();
    const double created = -(es.residual() + es.algorithmic);
    max_structure_excess_ = std::max(max_structure_excess_, created / scale_);
    if (created > params_.energy_tolerance * scale_)
      fail(system, record,
           sphfem::detail::cat("the structure created ", created, " J beyond the ", es.external_work,
                               " J of work done on it (", 100 * created / scale_, " % of the ", scale_,
                               " J scale, tolerance ", 100 * params_.energy_tolerance, " %)"));
    if (excess > params_.energy_tolerance)
      fail(system, record,
           sphfem::detail::cat("the total energy of fluid and structure grew by ", now - e0_, " J, ", 100 * excess,
                               " % of the ", scale_, " J scale (tolerance ", 100 * params_.energy_tolerance,
                               " %): the run is unstable"));
  }

  /// `system.step(dt)` then `check`; returns the step's record.
  auto step(System& system, typename System::Scalar dt) {
    auto r = system.step(dt);
    check(system, r);
    return r;
  }

  /// Writes or reads (`Ar::loading`, sphfem/io/checkpoint.hpp) the reference energies,
  /// the scale, the maxima so far and the call count (which sets the phase of the
  /// check every `params.every` calls).
  template <class Ar>
  void serialize(Ar& ar) {
    ar(e0_, w0_, scale_, max_excess_, max_structure_excess_, calls_);
  }

  /// Largest growth seen, as a fraction of the scale (negative: below the start).
  [[nodiscard]] double max_excess() const { return max_excess_; }
  /// Largest energy the structure created by itself (its kinetic + strain + dissipated
  /// energy beyond the work done on it), as a fraction of the scale.
  [[nodiscard]] double max_structure_excess() const { return max_structure_excess_; }
  /// Initial total energy, J.
  [[nodiscard]] double initial_energy() const { return e0_; }
  /// The scale of the tolerance, J.
  [[nodiscard]] double energy_scale() const { return scale_; }

 private:
  template <class Record>
  [[noreturn]] void fail(System& system, const Record& r, const std::string& what) const {
    using sph::step_limits;  // and, by argument-dependent lookup, a distributed fluid's (sphfem/mpi)
    const sph::StepLimits l = step_limits(system.fluid());
    std::string advice;
    if (r.dt > l.limit())
      advice = sphfem::detail::cat("Δt = ", r.dt, " s exceeds ", l.describe(), ": use Δt <= ", l.limit(), " s");
    else
      advice = sphfem::detail::cat("Δt = ", r.dt, " s is within ", l.describe());
    const auto facts = system.structure().integrator().stability();
    const std::string ratio =
        params_.added_mass_ratio >= 0 ? sphfem::detail::cat(" (this plate's: ", params_.added_mass_ratio, ")") : std::string();
    if (facts.added_mass_sensitive) {
      advice += sphfem::detail::cat(
          "; the plate is integrated with ", facts.name,
          ", which created energy at impacts once the water's added mass exceeds about ", wilson_added_mass_edge,
          " × the plate's mass (ρ_f L/(ρ_s t), contact::added_mass", ratio,
          "; docs/stability.md): use Newmark's average acceleration for a plate this light, or a heavier plate");
    } else {
      advice += sphfem::detail::cat("; the added-mass ratio ρ_f L/(ρ_s t)", ratio,
                                    " sets how hard the contact works: halve Δt, or make the plate heavier");
    }
    run_failure("contact::CoupledMonitor", r.step, r.time, what + "; " + advice);
  }

  CoupledMonitorParams params_;
  double e0_ = 0, w0_ = 0, scale_ = 1;
  double max_excess_ = -std::numeric_limits<double>::infinity();
  double max_structure_excess_ = -std::numeric_limits<double>::infinity();
  long long calls_ = 0;
};

}  // namespace sphfem::contact
