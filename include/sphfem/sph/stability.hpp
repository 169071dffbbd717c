#pragma once
/// \file
/// Stability guards for the fluid (docs/stability.md): the step limits of an
/// explicit weakly compressible SPH run (acoustic CFL, force, viscous), a check of
/// a fixed step against them before the run, and a run-time monitor that stops an
/// unstable run with a message saying what went wrong and what to change.
///
/// Limits (C = the fluid's Courant number `params().cfl`, h = smoothing length), the
/// formula of `sph/step_limit.hpp` that `Fluid::stable_dt` uses too:
///   acoustic   Δt ≤ C · h/(c₀ + |v|max)
///   force      Δt ≤ C · √(h/|a|max)
///   viscous    Δt ≤ C · Δt_ν, the viscosity's `step_limit`: for Monaghan's
///              0.125 h²/ν = h/(α c₀) (artificial viscosity ν = α h c₀/8, 2-D;
///              Morris et al. 1997; α > 0); × 0.1 for the Verlet integrator, from its
///              measured edges
/// Before a run |v|max is not known: the guard takes the larger of the present
/// maximum and the free-fall speed √(2 |g| H) over the fluid's height H (the
/// fastest a particle can move on the potential energy the fluid holds), unless
/// the caller gives an expected speed.

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <sphfem/core/error.hpp>
#include <sphfem/core/guard.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/sph/step_limit.hpp>

namespace sphfem::sph {

/// The step limits of a fluid, s (each already multiplied by the Courant number C).
struct StepLimits {
  double courant = 0;     ///< C, the fluid's Courant number
  double h = 0;           ///< smoothing length, m
  double c0 = 0;          ///< reference sound speed, m/s
  double speed = 0;       ///< |v|max used, m/s
  double acceleration = 0;  ///< |a|max used, m/s²
  double viscous_step = std::numeric_limits<double>::infinity();  ///< Δt_ν, s: the viscosity's limit under the integrator
  double acoustic = 0;    ///< C·h/(c₀ + |v|max), s
  double force = std::numeric_limits<double>::infinity();    ///< C·√(h/|a|max), s (inf when a = 0)
  double viscous = std::numeric_limits<double>::infinity();  ///< C·Δt_ν, s (inf without a viscous limit)
  /// The binding limit: the smallest of the three, s.
  [[nodiscard]] double limit() const { return std::min({acoustic, force, viscous}); }
  /// Name of the binding limit ("CFL", "force", "viscous").
  [[nodiscard]] const char* binding() const {
    if (acoustic <= force && acoustic <= viscous) return "CFL";
    return force <= viscous ? "force" : "viscous";
  }
  /// The binding limit's formula with its numbers, for messages.
  [[nodiscard]] std::string describe() const {
    const std::string b = binding();
    if (b == "CFL")
      return sphfem::detail::cat("the CFL limit C·h/(c₀+|v|max) = ", courant, "·", h, "/(", c0, "+", speed, ") = ", acoustic,
                         " s");
    if (b == "force")
      return sphfem::detail::cat("the force limit C·√(h/|a|max) = ", courant, "·√(", h, "/", acceleration, ") = ", force, " s");
    return sphfem::detail::cat("the viscous limit C·Δt_ν = ", courant, "·", viscous_step, " = ", viscous,
                               " s (Δt_ν: the viscosity's own limit, h/(α c₀) for Monaghan's, × 0.1 under Verlet)");
  }
};

namespace detail {
/// Unit vector along gravity (zero when there is no gravity).
template <class Vector>
Vector down(const Vector& g) {
  const auto n = g.norm();
  return n > 0 ? Vector(g / n) : Vector(Vector::Zero());
}
/// Vertical extent of the particles along gravity, m (0 without gravity).
template <class F>
double fluid_height(const F& fluid) {
  using Vector = typename F::Vector;
  const Vector d = down(fluid.gravity());
  const auto x = fluid.particles().x();
  if (x.cols() == 0 || d.squaredNorm() == 0) return 0;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (Index i = 0; i < x.cols(); ++i) {
    const double z = -static_cast<double>(d.dot(x.col(i)));
    lo = std::min(lo, z);
    hi = std::max(hi, z);
  }
  return hi - lo;
}
}  // namespace detail

/// The free-fall speed `√(2 |g| H)` over the fluid's vertical extent H, m/s.
template <class F>
[[nodiscard]] double free_fall_speed(const F& fluid) {
  return std::sqrt(2 * static_cast<double>(fluid.gravity().norm()) * detail::fluid_height(fluid));
}

/// The step limits of `fluid` now (see the file comment). `expected_speed` (m/s,
/// >= 0; default: the larger of the present |v|max and the free-fall speed)
/// replaces the unknown |v|max of the run. |a|max is the larger of the present
/// `|a + a_ext|` maximum and |g|.
template <class F>
[[nodiscard]] StepLimits step_limits(const F& fluid, double expected_speed = -1) {
  StepLimits l;
  const auto& pa = fluid.particles();
  const auto a = pa.a();
  const auto a_ext = pa.a_ext();
  double amax2 = static_cast<double>(fluid.gravity().squaredNorm());
  for (Index i = 0; i < pa.size(); ++i) amax2 = std::max(amax2, static_cast<double>((a.col(i) + a_ext.col(i)).squaredNorm()));
  l.courant = static_cast<double>(fluid.params().cfl);
  l.h = static_cast<double>(fluid.smoothing_length());
  l.c0 = static_cast<double>(fluid.eos().c0);
  l.speed = expected_speed >= 0 ? expected_speed
                                : std::max(static_cast<double>(fluid.max_speed()), free_fall_speed(fluid));
  l.acceleration = std::sqrt(amax2);
  l.viscous_step = viscous_step<typename F::IntegratorType>(fluid.models().viscosity, l.h, l.c0);
  const StepLimitParts<double> parts = step_limit_parts(l.courant, l.h, l.c0, l.speed, l.acceleration, l.viscous_step);
  l.acoustic = parts.acoustic;
  l.force = parts.force;
  l.viscous = parts.viscous;
  return l;
}

/// Checks a fixed step `dt` (s) against the fluid's step limits before a run.
/// Throws `std::invalid_argument` ("sphfem::sph::check_fixed_dt: dt must be <= ...")
/// naming the binding limit with its numbers and what to change, unless
/// `override == Override::allow`. Returns the limits either way. `expected_speed`
/// as in `step_limits`.
template <class F>
StepLimits check_fixed_dt(const F& fluid, double dt, Override override = Override::refuse, double expected_speed = -1) {
  require_positive(dt, "sph::check_fixed_dt", "dt");
  const StepLimits l = step_limits(fluid, expected_speed);
  if (dt > l.limit() && override == Override::refuse)
    throw std::invalid_argument(sphfem::detail::cat(
        "sphfem::sph::check_fixed_dt: dt must be <= ", l.limit(), " s (got ", dt, " s): Δt = ", dt, " s exceeds ",
        l.describe(), " for h = ", l.h, " m, c₀ = ", l.c0, " m/s, |v|max = ", l.speed, " m/s, |a|max = ", l.acceleration,
        " m/s²; use an adaptive step (Fluid::step_adaptive) or Δt <= ", l.limit(),
        " s, or pass Override::allow to run anyway"));
  return l;
}

/// Energies of a fluid, J (2-D: J per m of depth).
struct FluidEnergy {
  double kinetic = 0;    ///< Σ m v²/2
  double potential = 0;  ///< Σ -m g·x (gravitational)
  double internal = 0;   ///< Σ m ∫_{ρ₀}^{ρ} P/ρ'² dρ' (compression energy of the EOS)
  /// Total mechanical energy, J.
  [[nodiscard]] double total() const { return kinetic + potential + internal; }
};

/// The energies of the fluid's first `count` particles (0 … its particle count; a
/// distributed fluid's owned ones). The EOS compression energy is integrated by
/// 4-point Gauss–Legendre quadrature of `P(ρ)/ρ²` from ρ₀ (exact to round-off for
/// the density variations of a weakly compressible run, < 10 %).
template <class F>
[[nodiscard]] FluidEnergy fluid_energy(const F& fluid, Index count) {
  const auto& pa = fluid.particles();
  require(count >= 0 && count <= pa.size(), "sph::fluid_energy", "count",
          sphfem::detail::cat("lie in [0, ", pa.size(), "]"), count);
  const auto x = pa.x();
  const auto v = pa.v();
  const auto rho = pa.rho();
  const auto m = pa.m();
  const auto& eos = fluid.eos();
  const double r0 = eos.rho0;
  const auto g = fluid.gravity();
  static constexpr double gx[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
  static constexpr double gw[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
  FluidEnergy e;
  for (Index i = 0; i < count; ++i) {
    const double mi = static_cast<double>(m[i]), ri = static_cast<double>(rho[i]);
    e.kinetic += 0.5 * mi * static_cast<double>(v.col(i).squaredNorm());
    e.potential -= mi * static_cast<double>(g.dot(x.col(i)));
    double u = 0;
    const double half = (ri - r0) / 2, mid = (ri + r0) / 2;
    for (int k = 0; k < 4; ++k) {
      const double r = mid + half * gx[k];
      u += gw[k] * static_cast<double>(eos.pressure(r)) / (r * r);
    }
    e.internal += mi * half * u;
  }
  return e;
}

/// The fluid's energies (every particle).
template <class F>
[[nodiscard]] FluidEnergy fluid_energy(const F& fluid) {
  return fluid_energy(fluid, fluid.particles().size());
}

/// Parameters of the run-time monitor.
struct MonitorParams {
  /// Allowed growth of the total energy, as a fraction of the energy the fluid can
  /// release (initial kinetic + internal energy + gravitational energy above its
  /// lowest particle) (> 0). Viscosity only dissipates, so a stable run stays below 0.
  double energy_tolerance = 0.05;
  /// Allowed |v|max as a multiple of the free-fall speed (or of the initial |v|max
  /// when larger) (> 1).
  double speed_factor = 2.0;
  /// Check every this many steps (>= 1).
  int every = 1;

  /// Throws `std::invalid_argument` on a value out of range.
  void validate() const {
    require_positive(energy_tolerance, "sph::MonitorParams", "energy_tolerance");
    require(speed_factor > 1 && std::isfinite(speed_factor), "sph::MonitorParams", "speed_factor", "be finite and > 1",
            speed_factor);
    require(every >= 1, "sph::MonitorParams", "every", "be >= 1", every);
  }
};

namespace detail {
/// `releasable_energy` from the fluid's energies and its gravitational energy above
/// the lowest particle `release`, J: never below the smallest positive double.
inline double releasable(const FluidEnergy& e, double release) {
  const double scale = e.kinetic + std::abs(e.internal) + release;
  return scale > 0 ? scale : std::numeric_limits<double>::min();
}
}  // namespace detail

/// The energy the fluid can release, J (2-D: per m): its kinetic energy, the
/// magnitude of its Tait compression energy and the gravitational energy of every
/// particle above the lowest one (what falling can turn into motion). The scale of
/// the energy monitors' tolerances; never below the smallest positive double.
template <class F>
[[nodiscard]] double releasable_energy(const F& fluid) {
  const FluidEnergy e = fluid_energy(fluid);
  const auto g = fluid.gravity();
  const auto x = fluid.particles().x();
  const auto m = fluid.particles().m();
  double lowest = std::numeric_limits<double>::infinity();
  for (Index i = 0; i < x.cols(); ++i) lowest = std::min(lowest, -static_cast<double>(g.dot(x.col(i))));
  double release = 0;
  for (Index i = 0; i < x.cols(); ++i) release += static_cast<double>(m[i]) * (-static_cast<double>(g.dot(x.col(i))) - lowest);
  return detail::releasable(e, release);
}

/// Run-time stability monitor of a fluid: the total energy may not grow beyond what
/// the fluid holds at the start, and |v|max may not exceed a multiple of the
/// free-fall speed. `check` throws `std::runtime_error` naming step, time, what went
/// wrong and what to change; `step` advances the fluid and checks, and turns the
/// fluid's own blow-up error into one with the same advice.
template <class F>
class FluidMonitor {
 public:
  /// Records the initial energy and step limits of `fluid`. Throws
  /// `std::invalid_argument` on bad params.
  explicit FluidMonitor(const F& fluid, MonitorParams params = {}) : params_(params) {
    params_.validate();
    e0_ = fluid_energy(fluid).total() - fluid.gravity_work();
    limits_ = step_limits(fluid);
    scale_ = releasable_energy(fluid);
    speed_cap_ = params_.speed_factor * std::max(free_fall_speed(fluid), static_cast<double>(fluid.max_speed()));
  }

  /// Checks the fluid's present state (every `params.every` calls); `dt` (s) is the
  /// step in use, quoted in the message. Throws `std::runtime_error` on energy growth
  /// beyond the tolerance, a speed beyond the cap, or a non-finite energy.
  void check(const F& fluid, double dt) {
    if (++calls_ % params_.every != 0) return;
    const FluidEnergy e = fluid_energy(fluid);
    // What a changing gravity (a moving tank's frame) put in is not growth.
    const double growth = e.total() - fluid.gravity_work() - e0_;
    max_growth_ = std::max(max_growth_, growth / scale_);
    const double vmax = static_cast<double>(fluid.max_speed());
    max_speed_ = std::max(max_speed_, vmax);
    if (!std::isfinite(e.total()))
      fail(fluid, dt, "the fluid energy is not finite");
    if (growth > params_.energy_tolerance * scale_)
      fail(fluid, dt,
           sphfem::detail::cat("the total energy grew by ", growth, " J, ", growth / scale_ * 100,
                               " % of the ", scale_, " J the fluid can release (tolerance ",
                               params_.energy_tolerance * 100, " %): the run is unstable"));
    if (vmax > speed_cap_)
      fail(fluid, dt,
           sphfem::detail::cat("|v|max = ", vmax, " m/s exceeds ", params_.speed_factor,
                               " × the free-fall speed (", speed_cap_ / params_.speed_factor, " m/s): the run is unstable"));
  }

  /// `fluid.step(dt)` then `check`; a blow-up the fluid detects itself is
  /// rethrown as `std::runtime_error` with the same advice.
  void step(F& fluid, typename F::Scalar dt) {
    try {
      fluid.step(dt);
    } catch (const std::runtime_error& err) {
      throw std::runtime_error(sphfem::detail::cat(err.what(), "; ", advice(dt)));
    }
    check(fluid, static_cast<double>(dt));
  }

  /// Largest energy growth seen so far, as a fraction of the releasable energy.
  [[nodiscard]] double max_growth() const { return max_growth_; }
  /// Largest |v|max seen so far, m/s.
  [[nodiscard]] double max_speed() const { return max_speed_; }
  /// Initial total energy, J.
  [[nodiscard]] double initial_energy() const { return e0_; }
  /// The energy the fluid can release (the scale of the tolerance), J.
  [[nodiscard]] double energy_scale() const { return scale_; }
  /// The step limits at the start.
  [[nodiscard]] const StepLimits& limits() const { return limits_; }

 private:
  [[nodiscard]] std::string advice(double dt) const {
    if (dt > limits_.limit())
      return sphfem::detail::cat("Δt = ", dt, " s exceeds ", limits_.describe(), "; use an adaptive step or Δt <= ",
                                 limits_.limit(), " s");
    return sphfem::detail::cat("Δt = ", dt, " s is within ", limits_.describe(),
                               ", so reduce the Courant number, raise the viscosity α or add density diffusion");
  }
  [[noreturn]] void fail(const F& fluid, double dt, const std::string& what) const {
    run_failure("sph::FluidMonitor", fluid.step_count(), fluid.time(), what + "; " + advice(dt));
  }

  MonitorParams params_;
  StepLimits limits_;
  double e0_ = 0, scale_ = 1, speed_cap_ = 0;
  double max_growth_ = -std::numeric_limits<double>::infinity(), max_speed_ = 0;
  long long calls_ = 0;
};

}  // namespace sphfem::sph
