#pragma once
/// \file
/// Stability guards for the structure (docs/stability.md): the largest natural
/// frequency ω_max (generalized eigenproblem, or the cheap element-by-element upper
/// bound), the step limit of each integrator, a check of a fixed step before the run,
/// and a run-time energy monitor.
///
/// Limits for a linear undamped structure, Ω = ω_max Δt:
///   central difference          Ω ≤ 2                (Δt ≤ 2/ω_max; Rayleigh damping in the
///                                                    solver's velocity form leaves it at 2)
///   Newmark, 2β < γ             Ω ≤ 1/√(γ/2 − β)     (unconditional for 2β ≥ γ ≥ 1/2)
///   Wilson-θ                    unconditional for θ ≥ 1.37 (exactly: θ ≥ 1.366);
///                               below, the spectral radius of the amplification
///                               matrix exceeds 1 beyond a critical Ω(θ)
///                               (`wilson_critical_omega_dt`, integrators/wilson_theta.hpp).
/// Each integrator states its limit and its wording in `stability()` (`StabilityFacts`);
/// `structure_limits` reads that, so a new integrator needs no change here.
/// Element bound (Irons): ω_max² = max_u uᵀKu/uᵀMu ≤ max_e max_{u_e} u_eᵀK_e u_e/u_eᵀM_e u_e,
/// because K = Σ K_e and M = Σ M_e with every M_e positive definite; so
/// `element_frequency_bound` ≥ ω_max and 2/bound is a safe (smaller) step.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <sphfem/core/error.hpp>
#include <sphfem/core/guard.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/fem/integrators/central_difference.hpp>
#include <sphfem/fem/integrators/newmark.hpp>
#include <sphfem/fem/integrators/wilson_theta.hpp>
#include <sphfem/fem/solver.hpp>
#include <sphfem/fem/structure.hpp>

namespace sphfem::fem {

/// The element-by-element bound on ω_max.
struct FrequencyBound {
  double omega = 0;   ///< max over elements of the element's largest ω, rad/s (>= ω_max)
  Index element = -1; ///< the element that gives it
};

/// Upper bound on the largest natural angular frequency (rad/s) of the constrained
/// structure: the largest `√λ` of `K_e φ = λ M_e φ` over the elements, on each
/// element's free dofs, with the structure's mass kind (consistent or lumped) and
/// the small-strain stiffness. Cost O(elements); no global eigenproblem.
template <SpaceLike S, Element E>
[[nodiscard]] FrequencyBound element_frequency_bound(const Structure<S, E>& st) {
  constexpr int nd = S::dim * E::nodes;
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic>;
  const auto& mesh = st.mesh();
  FrequencyBound b;
  for (Index e = 0; e < mesh.num_elements(); ++e) {
    const auto& mat = st.element_material(e);
    const auto C = mat.voigt();
    const auto& q = mesh.element(e);
    const auto& cache = st.element_cache(e);
    typename E::Result r;
    E::template evaluate<true>(cache, C, E::NodeBlock::Zero().eval(), false, r);
    const auto Me = E::mass(cache, mat.rho);
    std::vector<int> free;
    for (int a = 0; a < E::nodes; ++a)
      for (int c = 0; c < S::dim; ++c)
        if (st.free_index(S::dim * q[a] + c) >= 0) free.push_back(S::dim * a + c);
    const int n = static_cast<int>(free.size());
    if (n == 0) continue;
    Mat K(n, n), M = Mat::Zero(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const int di = free[static_cast<std::size_t>(i)], dj = free[static_cast<std::size_t>(j)];
        K(i, j) = static_cast<double>(r.K(di, dj));
        if (di % S::dim != dj % S::dim) continue;
        if (st.options().lumped_mass) {
          if (di == dj) M(i, j) = static_cast<double>(Me.row(di / S::dim).sum());
        } else {
          M(i, j) = static_cast<double>(Me(di / S::dim, dj / S::dim));
        }
      }
    static_assert(nd > 0);
    Eigen::GeneralizedSelfAdjointEigenSolver<Mat> es(K, M, Eigen::EigenvaluesOnly);
    const double w = std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff()));
    if (w > b.omega) b.omega = w, b.element = e;
  }
  return b;
}

/// Where ω_max comes from: the generalized eigenproblem `K₀φ = ω²Mφ` (exact; dense,
/// O(n³) in the free dofs), the element bound (an upper bound, O(elements)), or
/// `automatic` (the eigenproblem up to 2000 free dofs, the bound above).
enum class OmegaSource { eigenproblem, element_bound, automatic };

/// ω_max of the constrained structure, rad/s, from `source`.
template <SpaceLike S, Element E>
[[nodiscard]] double max_frequency(const Structure<S, E>& st, OmegaSource source = OmegaSource::automatic) {
  if (source == OmegaSource::automatic)
    source = st.num_free() <= 2000 ? OmegaSource::eigenproblem : OmegaSource::element_bound;
  if (source == OmegaSource::element_bound) return element_frequency_bound(st).omega;
  return static_cast<double>(st.max_frequency());
}

/// The central-difference limit `2/ω_max`, s.
template <SpaceLike S, Element E>
[[nodiscard]] double central_difference_limit(const Structure<S, E>& st, OmegaSource source = OmegaSource::automatic) {
  return 2 / max_frequency(st, source);
}

/// The step limits of a structure with an integrator.
struct StructureLimits {
  double omega_max = 0;   ///< largest natural angular frequency used, rad/s
  bool omega_is_bound = false;  ///< ω_max is the element bound (an upper bound), not the eigenvalue
  double T_min = 0;       ///< shortest period 2π/ω_max, s
  double critical_omega_dt = std::numeric_limits<double>::infinity();  ///< Ω_crit of the integrator (inf: unconditional)
  double limit = std::numeric_limits<double>::infinity();  ///< Ω_crit/ω_max, s (inf: unconditional)
  std::string scheme;     ///< integrator and its limit, for messages
  std::string remedy;     ///< what to change when Δt exceeds the limit (`StabilityFacts::remedy`)
};

/// The limits of `integrator` on `structure` (see the file comment), from the
/// integrator's `stability()` and ω_max from `source`.
template <SpaceLike S, Element E, TimeIntegrator I>
[[nodiscard]] StructureLimits structure_limits(const Structure<S, E>& st, const I& integrator,
                                               OmegaSource source = OmegaSource::automatic) {
  StructureLimits l;
  if (source == OmegaSource::automatic)
    source = st.num_free() <= 2000 ? OmegaSource::eigenproblem : OmegaSource::element_bound;
  l.omega_is_bound = source == OmegaSource::element_bound;
  l.omega_max = max_frequency(st, source);
  l.T_min = 2 * std::numbers::pi / l.omega_max;
  const char* w = l.omega_is_bound ? "ω_max (element bound)" : "ω_max";
  const StabilityFacts f = integrator.stability();
  l.critical_omega_dt = f.critical_omega_dt;
  l.scheme = std::isfinite(f.critical_omega_dt)
                 ? sphfem::detail::cat(f.stability, " ", f.critical_omega_dt, "/", w, " = ",
                                       f.critical_omega_dt / l.omega_max, " s")
                 : f.stability;
  l.remedy = f.remedy;
  l.limit = l.critical_omega_dt / l.omega_max;
  return l;
}

namespace detail {
inline std::string structure_advice(const StructureLimits& l, double dt) {
  if (dt > l.limit) return sphfem::detail::cat(l.remedy, " or Δt <= ", l.limit, " s");
  return sphfem::detail::cat("Δt = ", dt, " s is within ", l.scheme,
             " for the linear structure; reduce Δt (large rotations stiffen the tangent) or add damping");
}
}  // namespace detail

/// Checks a fixed step `dt` (s) of `solver`'s integrator against its limit on the
/// solver's structure before the run. Throws `std::invalid_argument`
/// ("sphfem::fem::check_fixed_dt: dt must be <= ...: Δt = ... exceeds the
/// central-difference limit 2/ω_max = ... s for this mesh; use Wilson-θ or Δt <= ...")
/// unless `override == Override::allow`. Returns the limits either way.
template <SpaceLike S, Element E, TimeIntegrator I, DampingModel D>
StructureLimits check_fixed_dt(const Solver<S, E, I, D>& solver, double dt, Override override = Override::refuse,
                               OmegaSource source = OmegaSource::automatic) {
  require_positive(dt, "fem::check_fixed_dt", "dt");
  const StructureLimits l = structure_limits(solver.structure(), solver.integrator(), source);
  if (dt > l.limit && override == Override::refuse)
    throw std::invalid_argument(sphfem::detail::cat(
        "sphfem::fem::check_fixed_dt: dt must be <= ", l.limit, " s (got ", dt, " s): Δt = ", dt, " s (Δt/T_min = ",
        dt / l.T_min, ") exceeds ", l.scheme, " for this mesh; ", detail::structure_advice(l, dt),
        ", or pass Override::allow to run anyway"));
  return l;
}

/// Parameters of the structural energy monitor.
struct StructureMonitorParams {
  /// Allowed growth of the mechanical energy beyond the energy budget (initial
  /// energy + external work − damping work), as a fraction of the budget's scale
  /// (|initial| + |external work| + damping work) (> 0).
  double energy_tolerance = 0.05;
  /// Absolute floor of that scale, J (>= 0; keeps a structure at rest under no
  /// load from tripping on round-off).
  double absolute_tolerance = 1e-12;
  /// Check every this many steps (>= 1).
  int every = 1;

  /// Throws `std::invalid_argument` on a value out of range.
  void validate() const {
    require_positive(energy_tolerance, "fem::StructureMonitorParams", "energy_tolerance");
    require_non_negative(absolute_tolerance, "fem::StructureMonitorParams", "absolute_tolerance");
    require(every >= 1, "fem::StructureMonitorParams", "every", "be >= 1", every);
  }
};

/// Run-time energy monitor of a structural run with a fixed step `dt`: the
/// mechanical energy (kinetic + strain; for central difference the quantity it
/// conserves, kinetic + strain − Δt²/8 üᵀMü) may not exceed the initial energy plus
/// the external work minus the damping work. `check` throws `std::runtime_error`
/// naming step, time, the energies and what to change; `step` advances and checks,
/// and adds the same advice to the solver's own failures (non-finite state,
/// inverted element, Newton failure).
template <class Solver>
class StructureMonitor {
 public:
  using VectorX = typename Solver::VectorX;

  /// Records the initial energy and the limits of the solver's integrator for `dt`
  /// (s, > 0). Throws `std::invalid_argument` on bad input.
  StructureMonitor(const Solver& solver, double dt, StructureMonitorParams params = {},
                   OmegaSource source = OmegaSource::automatic)
      : params_(params), dt_(dt) {
    params_.validate();
    require_positive(dt, "fem::StructureMonitor", "dt");
    limits_ = structure_limits(solver.structure(), solver.integrator(), source);
    e0_ = mechanical_energy(solver);
    const Energy e = solver.energy();
    w0_ = e.external_work;
    d0_ = e.dissipated;
  }

  /// The monitored mechanical energy of the committed state, J.
  [[nodiscard]] double mechanical_energy(const Solver& solver) const {
    const Energy e = solver.energy();
    double m = e.kinetic + e.strain;
    if constexpr (std::remove_cvref_t<decltype(solver.integrator())>::explicit_scheme) {
      const VectorX a = solver.structure().restrict(solver.acceleration());
      m -= dt_ * dt_ / 8 * static_cast<double>(a.dot(solver.structure().mass() * a));
    }
    return m;
  }

  /// Checks the committed state (every `params.every` calls).
  void check(const Solver& solver) {
    if (++calls_ % params_.every != 0) return;
    const Energy e = solver.energy();
    const double now = mechanical_energy(solver);
    const double work = e.external_work - w0_, damp = e.dissipated - d0_;
    const double budget = e0_ + work - damp;
    const double scale = std::abs(e0_) + std::abs(work) + std::abs(damp) + params_.absolute_tolerance;
    const double excess = now - budget;
    max_excess_ = std::max(max_excess_, excess / scale);
    if (!std::isfinite(now)) fail(solver, "the structural energy is not finite");
    if (excess > params_.energy_tolerance * scale)
      fail(solver, sphfem::detail::cat("the mechanical energy ", now, " J exceeds the budget ", budget,
                                       " J (initial ", e0_, " J + external work ", work, " J − damping ", damp,
                                       " J) by ", excess / scale * 100, " % (tolerance ",
                                       params_.energy_tolerance * 100, " %): the run is unstable"));
  }

  /// `solver.step(dt, f_end)` with the monitor's dt, then `check`.
  void step(Solver& solver, const VectorX& f_end) {
    try {
      solver.step(dt_, f_end);
    } catch (const std::runtime_error& err) {
      throw std::runtime_error(sphfem::detail::cat(err.what(), "; Δt = ", dt_, " s, Δt/T_min = ", dt_ / limits_.T_min,
                                                   ": ", detail::structure_advice(limits_, dt_)));
    }
    check(solver);
  }

  /// Largest energy excess seen, as a fraction of the scale (negative: below budget).
  [[nodiscard]] double max_excess() const { return max_excess_; }
  /// The integrator's limits on this structure.
  [[nodiscard]] const StructureLimits& limits() const { return limits_; }
  /// The step, s.
  [[nodiscard]] double dt() const { return dt_; }

 private:
  [[noreturn]] void fail(const Solver& solver, const std::string& what) const {
    run_failure("fem::StructureMonitor", solver.step_count(), solver.time(),
                sphfem::detail::cat(what, "; Δt = ", dt_, " s (Δt/T_min = ", dt_ / limits_.T_min, ") against ",
                                    limits_.scheme, ": ", detail::structure_advice(limits_, dt_)));
  }

  StructureMonitorParams params_;
  double dt_ = 0;
  StructureLimits limits_;
  double e0_ = 0, w0_ = 0, d0_ = 0;
  double max_excess_ = -std::numeric_limits<double>::infinity();
  long long calls_ = 0;
};

}  // namespace sphfem::fem
