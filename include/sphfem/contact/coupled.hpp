#pragma once
/// \file
/// The coupled fluid-structure step (paper §3, docs/coupling.md). One shared Δt:
///
///     fluid.step(dt, hook):  hook = { structure.begin_step(dt); coupling.exchange(...) }
///     structure.commit()
///
/// The hook runs when the fluid's accelerations at the current configuration are
/// known and before anything moves, so the exchange can predict the particles'
/// end-of-step positions and hand them a constant extra acceleration (`a_ext`)
/// for the whole step; the structure is solved for the end of the step with the
/// coupling's nodal forces, and committed after the fluid moved.
///
/// Sub-stepping option (`CoupledParams::structure_substeps = k`): the structure
/// takes k steps of Δt/k per fluid step; the first k − 1 carry the previous
/// step's coupling forces (explicitly, and are committed inside the hook), the
/// last is the coupled one (its compliance enters the contact solve). Meant for a
/// conditionally stable structural integrator (central difference) whose limit
/// 2/ω_max is below the fluid's Δt; Wilson-θ and Newmark need k = 1.

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <sphfem/contact/contact_mechanics.hpp>
#include <sphfem/contact/coupling.hpp>
#include <sphfem/contact/boundary.hpp>
#include <sphfem/core/error.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::contact {

/// Driver parameters.
struct CoupledParams {
  int structure_substeps = 1;  ///< structure steps per fluid step (≥ 1; see the file comment)
  double check_depth = 3.0;    ///< the after-step penetration check sees particles up to check_depth·dx inside (> 0)

  /// Throws `std::invalid_argument` on a value outside its range.
  void validate() const {
    require(structure_substeps >= 1, "contact::CoupledParams", "structure_substeps", "be >= 1", structure_substeps);
    require_positive(check_depth, "contact::CoupledParams", "check_depth");
  }
};

/// What one coupled step did (forces in N, energies in J; 2-D: per m of depth).
template <SpaceLike S>
struct CoupledStepRecord {
  using Vector = typename S::Vector;
  long long step = 0;               ///< fluid step count after the step
  double time = 0;                  ///< fluid time after the step, s
  double dt = 0;                    ///< the step, s
  Index contacts = 0;               ///< contacts carrying force (λ > 0)
  Index candidates = 0;             ///< candidate contacts of the last pass
  int passes = 0;                   ///< contact solves this step
  int solver_iterations = 0;        ///< active-set iterations this step
  bool converged = false;           ///< predicted gaps within tolerance and every contact solve converged
  Vector force_on_fluid = Vector::Zero();      ///< Σ of the contact forces on the particles (impulse / Δt with the kick, else m a_ext), N
  Vector force_on_structure = Vector::Zero();  ///< Σ of the nodal coupling forces, N
  double predicted_min_gap = 0;     ///< smallest predicted end-of-step gap g (after r_c), m
  double max_penetration = 0;       ///< deepest particle inside the structure after the step (≥ 0), m
  Index particles_inside = 0;       ///< particles inside the structure after the step
  double contact_work = 0;          ///< work of the coupling forces on the structure this step, J
  double transferred_energy = 0;    ///< the same, summed since the start, J
};

}  // namespace sphfem::contact

namespace sphfem::detail {

/// What a coupled driver carries from step to step on the structure's side, and the
/// steps it takes there around the exchange (`CoupledSystem`, and
/// `mpi::DistributedCoupledSystem` with the structure replicated on every rank).
template <class VectorX>
struct StructureSide {
  VectorX load;            ///< every other end-of-step load (full dofs), N
  VectorX f_prev;          ///< the last step's coupling force (full dofs), N
  double transferred = 0;  ///< work of the coupling forces on the structure since the start, J
  double work = 0;         ///< the same, this step so far, J

  /// Starts a step: the first k − 1 of k sub-steps of length h (s), each under load +
  /// f_prev and committed (explicit coupling), their work counted.
  template <class Structure>
  void explicit_substeps(Structure& structure, double h, int k) {
    work = 0;
    for (int s = 0; s + 1 < k; ++s) {
      const VectorX u0 = structure.displacement();
      structure.begin_step(h);
      const VectorX& u1 = structure.solve_step(load + f_prev);
      work += static_cast<double>(f_prev.dot(u1 - u0));
      structure.commit();
    }
  }
  /// Ends a step after the fluid moved: commits the coupled sub-step, whose coupling
  /// force went from f_prev to `nodal_force` (the work by the trapezoid rule).
  template <class Structure>
  void commit(Structure& structure, const VectorX& nodal_force) {
    const VectorX u0 = structure.displacement();
    structure.commit();
    work += 0.5 * static_cast<double>((f_prev + nodal_force).dot(structure.displacement() - u0));
    f_prev = nodal_force;
    transferred += work;
  }
  /// Writes or reads (`Ar::loading`) the loads and the transferred energy, then the
  /// coupling policy's state when it has a `serialize`; a read refuses (`ar.fail`)
  /// loads of another size than `n_dofs`.
  template <class Ar, class CouplingT>
  void serialize(Ar& ar, CouplingT& coupling, Index n_dofs) {
    ar(load, f_prev, transferred);
    if constexpr (requires { coupling.serialize(ar); }) coupling.serialize(ar);
    if constexpr (Ar::loading)
      if (load.size() != n_dofs || f_prev.size() != n_dofs)
        ar.fail("its coupling loads do not have this structure's number of degrees of freedom");
  }
  /// The step's record from its exchange (the penetration fields left at 0).
  template <SpaceLike S, class Scalar>
  [[nodiscard]] contact::CoupledStepRecord<S> record(const contact::ExchangeRecord<S>& ex, long long step, double time, Scalar dt) const {
    contact::CoupledStepRecord<S> r;
    r.step = step;
    r.time = time;
    r.dt = static_cast<double>(dt);
    r.contacts = ex.contacts;
    r.candidates = ex.candidates;
    r.passes = ex.passes;
    r.solver_iterations = ex.solver_iterations;
    r.converged = ex.converged;
    r.force_on_fluid = ex.force_on_fluid;
    r.force_on_structure = ex.force_on_structure;
    r.predicted_min_gap = static_cast<double>(ex.predicted_min_gap);
    r.contact_work = work;
    r.transferred_energy = transferred;
    return r;
  }
};

/// The after-step check: the particles of `x` inside the committed structure (d < 0),
/// down to `check_depth`·dx. Keeps its search and scratch between steps.
template <SpaceLike S>
class PenetrationCheck {
 public:
  using Scalar = typename S::Scalar;
  using Positions = Eigen::Matrix<Scalar, S::dim, Eigen::Dynamic>;
  /// The deepest penetration (m, ≥ 0) and the count of particles inside.
  template <class Structure>
  std::pair<double, Index> operator()(const Structure& structure, const Eigen::Ref<const Positions>& x, Scalar dx,
                                      double check_depth) {
    const Scalar tiny = Scalar(1e-9) * dx;
    if (!search_)
      search_.emplace(contact::SearchParams<Scalar>{.contact_radius = tiny, .margin = 0, .max_depth = Scalar(check_depth) * dx});
    const Index n_nodes = structure.num_nodes();
    nodes_.resize(S::dim, n_nodes);
    for (Index q = 0; q < n_nodes; ++q) nodes_.col(q) = structure.node_position(q);
    contact::boundary_facets_into<S::dim>(structure, facets_);
    search_->build(nodes_, facets_);
    const auto inside = search_->find(x);
    double worst = 0;
    for (const auto& c : inside) worst = std::max(worst, -static_cast<double>(c.gap + tiny));
    return {worst, static_cast<Index>(inside.size())};
  }

 private:
  std::optional<contact::BoundarySearch<S>> search_;
  Positions nodes_;
  std::vector<contact::Facet<S::dim>> facets_;
};

/// What a coupled step appends to a structure failure (see `CoupledSystem::structure_failure_advice`).
inline constexpr const char* structure_failure_advice =
    " -- in a coupled step: rerun with Δt halved, and halved again. If a smaller Δt runs, the step was too large "
    "for the plate's Newton solve (thin or soft plates need a smaller one; keep it). If the failure stays at the "
    "same time for every Δt, the plate is crushed: a St Venant-Kirchhoff element loses all stiffness past 42 % "
    "compression (stretch 1/√3; in plane strain it resists at most ≈ 0.24 E laterally free, 0.73 E confined), so "
    "a smaller Δt, sub-steps or more "
    "elements do not help: use a stiffer plate (E well above 4× the peak water pressure on it; docs/validation.md) "
    "or the neo-Hookean law (fem::Q4Eas<S, fem::NeoHookeanLaw>, in 3-D fem::Hex8Eas<S, fem::NeoHookeanLaw>), which stiffens in compression; a soft plate "
    "that the flow lays down also needs the tank's walls (fem::Structure::set_walls), or it is pressed through the floor";

/// Rethrows a structure failure (its run_failure messages start with "sphfem::fem::")
/// with the advice above and the coupled Δt; anything else passes unchanged.
template <class Scalar>
[[noreturn]] void rethrow_with_advice(const std::runtime_error& e, Scalar dt) {
  const std::string what = e.what();
  if (what.rfind("sphfem::fem::", 0) != 0) throw;
  throw std::runtime_error(cat(what, " (coupled Δt = ", dt, " s)", structure_failure_advice));
}

}  // namespace sphfem::detail

namespace sphfem::contact {

/// A fluid coupled to a structure by the coupling policy `C` (default: the
/// paper's contact mechanics). Holds references: `fluid` and `structure` must
/// outlive it. `Fluid` offers the seam of `sph::Fluid` (`CoupledFluid`: `step(dt, hook)`,
/// `particles()`, `predicted_position`, `spacing()`, ...), `Structure` that of
/// `fem::Solver` (`CoupledStructure`: `begin_step`, `solve_step`, `compliance`,
/// `commit`, `boundary_segments` or `boundary_faces`, `node_position`, ...), both in coupling.hpp.
template <CoupledFluid Fluid, CoupledStructure Structure, class C = ContactMechanics<typename Fluid::Space>>
  requires Coupling<C, Fluid, Structure>
class CoupledSystem {
 public:
  using Space = typename Fluid::Space;
  using Scalar = typename Space::Scalar;
  using Vector = typename Space::Vector;
  using VectorX = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Record = CoupledStepRecord<Space>;

  /// Couples `fluid` and `structure`. Throws `std::invalid_argument` on bad params.
  CoupledSystem(Fluid& fluid, Structure& structure, C coupling = C{}, CoupledParams params = {})
      : fluid_(fluid), structure_(structure), coupling_(std::move(coupling)), params_(params) {
    params_.validate();
    coupling_.template accept_fluid<Fluid>();
    side_.load = VectorX::Zero(structure_.num_dofs());
    side_.f_prev = side_.load;
  }

  /// Every other end-of-step load on the structure (full dofs, N), applied each
  /// step (e.g. `structure().structure().body_force(g)` plus point loads).
  /// Throws `std::invalid_argument` on a wrong size.
  void set_structure_load(const VectorX& f) {
    require(f.size() == structure_.num_dofs(), "contact::CoupledSystem", "load.size()",
            detail::cat("equal num_dofs() = ", structure_.num_dofs()), f.size());
    side_.load = f;
  }
  /// The structure load set by `set_structure_load`, N.
  [[nodiscard]] const VectorX& structure_load() const { return side_.load; }

  /// Advances both domains by `dt` (s, > 0) and reports the step. Throws
  /// `std::invalid_argument` on a bad dt, `std::runtime_error` (naming step and
  /// time) when either domain fails; a structure failure carries
  /// `structure_failure_advice` (what to change).
  Record step(Scalar dt) {
    require(std::isfinite(static_cast<double>(dt)) && dt > Scalar(0), "contact::CoupledSystem::step", "dt",
            "be finite and > 0", dt);
    const int k = params_.structure_substeps;
    ExchangeRecord<Space> ex;
    fluid_.step(dt, [&](Fluid& f, Scalar dt_fluid) {
      try {
        side_.explicit_substeps(structure_, static_cast<double>(dt) / k, k);
        structure_.begin_step(static_cast<double>(dt) / k);
        ex = coupling_.exchange(f, structure_, dt_fluid, side_.load);
      } catch (const std::runtime_error& e) {
        detail::rethrow_with_advice(e, dt);
      }
    });
    side_.commit(structure_, ex.nodal_force);
    coupling_.finish(fluid_, structure_);
    Record r = side_.template record<Space>(ex, fluid_.step_count(), fluid_.time(), dt);
    std::tie(r.max_penetration, r.particles_inside) =
        check_(structure_, fluid_.particles().x(), fluid_.spacing(), params_.check_depth);
    return r;
  }

  /// Writes or reads (`Ar::loading`, sphfem/io/checkpoint.hpp) what the driver
  /// carries between steps: the structure load, the previous step's coupling force
  /// (the sub-steps' load and the work's trapezoid), the transferred energy, and the
  /// coupling policy's state when it has a `serialize`. Not the fluid or the
  /// structure: they are archived by their owners.
  template <class Ar>
  void serialize(Ar& ar) {
    side_.serialize(ar, coupling_, structure_.num_dofs());
  }

  /// Work of the coupling forces on the structure since the start, J.
  [[nodiscard]] double transferred_energy() const { return side_.transferred; }
  /// The fluid.
  [[nodiscard]] Fluid& fluid() { return fluid_; }
  /// The structure.
  [[nodiscard]] Structure& structure() { return structure_; }
  /// The coupling policy.
  [[nodiscard]] C& coupling() { return coupling_; }
  /// The driver parameters.
  [[nodiscard]] const CoupledParams& params() const { return params_; }

  /// What `step` appends to a structure failure (an inverted element, a Newton
  /// solve that did not converge, a non-finite state) inside a coupled step.
  static constexpr const char* structure_failure_advice = detail::structure_failure_advice;

 private:
  Fluid& fluid_;
  Structure& structure_;
  C coupling_;
  CoupledParams params_;
  detail::StructureSide<VectorX> side_;
  detail::PenetrationCheck<Space> check_;
};

}  // namespace sphfem::contact
