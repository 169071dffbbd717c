#pragma once
/// \file
/// The paper's coupling (§3, METHOD.md §3): contact mechanics between fluid
/// particles (contactors) and the structure's boundary segments (targets). One
/// exchange, inside the fluid's step hook, after `structure.begin_step(dt)`:
///
/// 1. solve the structure with the previous step's contact forces as the guess;
/// 2. a_ext = 0 for every particle; predict the end-of-step positions (SPH moves
///    the particles over [t, t + δt], paper §3);
/// 3. search the predicted positions against the end-of-step boundary facets
///    (segments in 2-D, quadrilateral faces in 3-D);
/// 4. solve eq. 22 for λ ≥ 0 (Schur complement, active set; the gaps are shifted
///    by the loads already on both sides, so λ is the total force);
/// 5. give the contact particles λ (eq. 2's Δλ term: the contact takes them out
///    over the pseudo interval [t + δt, t + Δt]), as an impulse before the drift
///    (default) or as a_ext = λ n / m held over the step (`ContactKick`); re-solve the
///    structure under load + nodal forces (eq. 16-17);
/// 6. re-search with the updated structure and the loaded predictions; repeat 4-5
///    while a predicted gap is below −tolerance (at most `max_passes` solves).

#include <algorithm>
#include <any>
#include <cmath>
#include <limits>
#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <sphfem/contact/contact_solve.hpp>
#include <sphfem/contact/coupling.hpp>
#include <sphfem/contact/reservation.hpp>
#include <sphfem/contact/boundary.hpp>
#include <sphfem/core/error.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::contact {

/// How the contact force λ reaches a contact particle over the step (docs/coupling.md,
/// "The contact impulse"). Both close the predicted end-of-step gap.
enum class ContactKick {
  /// An impulse Δt λ n on the particle's velocity before the drift; the structure carries
  /// λ at the end of the step. The particle ends the step with the velocity that put it on
  /// the surface: its approach is stopped (an inelastic contact, as a fluid meets a wall).
  /// Needs a fluid integrator whose hook velocity carries into the drift and the end of
  /// the step (`sph::LeapFrog`).
  before_drift,
  /// The paper's literal reading: a_ext = λ n / m held over the whole step. The second
  /// half of the step pushes on after the particle reached the surface, so its normal
  /// velocity relative to the structure reverses (an elastic bounce, v_n → −v_n) and a
  /// resting particle's force alternates from step to step: a load at the step's Nyquist
  /// frequency that feeds the structure's highest modes (docs/coupling.md).
  held_over_step
};

/// Contact-mechanics parameters, as multiples of the fluid's spacing dx (so one
/// set fits every resolution).
struct ContactParams {
  double contact_radius = 0.5;    ///< r_c / dx (> 0; METHOD.md: 1/2)
  double margin = 0.25;           ///< candidates with g < margin·dx join the active-set solve (≥ 0)
  double max_depth = 2.0;         ///< particles deeper than max_depth·dx behind a face are ignored (> 0)
  double pass_tolerance = 0.01;   ///< accept a pass when every predicted gap ≥ −pass_tolerance·dx (≥ 0)
  int max_passes = 3;             ///< contact solves per step (≥ 1)
  int max_solver_iterations = 50; ///< active-set iterations per solve (≥ 1)
  /// Normal restitution of the contact particles after the step, in [0, 1]. 1 is the
  /// paper: a constant a_ext that closes the gap over the step reverses the normal
  /// approach velocity (an elastic bounce). e < 1 removes (1 − e) of the separating
  /// normal velocity relative to the structure after the step (`finish`).
  double restitution = 1.0;
  /// How λ acts on the particles (default: an impulse before the drift, no bounce).
  ContactKick kick = ContactKick::before_drift;

  /// Throws `std::invalid_argument` on a value outside its range.
  void validate() const {
    const char* w = "contact::ContactParams";
    require_positive(contact_radius, w, "contact_radius");
    require_non_negative(margin, w, "margin");
    require_positive(max_depth, w, "max_depth");
    require_non_negative(pass_tolerance, w, "pass_tolerance");
    require(max_passes >= 1, w, "max_passes", "be >= 1", max_passes);
    require(max_solver_iterations >= 1, w, "max_solver_iterations", "be >= 1", max_solver_iterations);
    require(restitution >= 0.0 && restitution <= 1.0, w, "restitution", "lie in [0, 1]", restitution);
    require(kick == ContactKick::before_drift || kick == ContactKick::held_over_step, w, "kick",
            "be before_drift or held_over_step", static_cast<int>(kick));
  }
};

/// Adapts a structure's `compliance(df)` (and its blocked `compliance_columns(dofs)`
/// and `compliance_block(df)`, where it has them) to `ComplianceColumns`.
template <class Structure, class VectorX>
struct StructureCompliance {
  const Structure* structure = nullptr;
  /// The structure's end-of-step displacement response to `df`.
  [[nodiscard]] VectorX operator()(const VectorX& df) const { return structure->compliance(df); }
  /// The responses to unit loads at `dofs`, one column each.
  [[nodiscard]] auto columns(const std::vector<Index>& dofs) const
    requires requires(const Structure& s) { s.compliance_columns(dofs); }
  {
    return structure->compliance_columns(dofs);
  }
  /// The responses to the loads in the columns of `df` (full dofs × m).
  template <class MatrixX>
  [[nodiscard]] auto block(const MatrixX& df) const
    requires requires(const Structure& s) { s.compliance_block(df); }
  {
    return structure->compliance_block(df);
  }
  /// `columns(dofs)` written into `out` (full dofs × dofs.size()).
  template <class Out>
  void columns_into(const std::vector<Index>& dofs, Out&& out) const
    requires requires(const Structure& s) { s.compliance_columns_into(dofs, out); }
  {
    structure->compliance_columns_into(dofs, out);
  }
  /// `block(df)` written into `out` (full dofs × df.cols()).
  template <class MatrixX, class Out>
  void block_into(const MatrixX& df, Out&& out) const
    requires requires(const Structure& s) { s.compliance_block_into(df, out); }
  {
    structure->compliance_block_into(df, out);
  }
};

/// The paper's coupling policy (a model of `Coupling`). Keeps the last step's
/// nodal contact forces as the next step's first guess.
template <SpaceLike S>
class ContactMechanics {
 public:
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  using VectorX = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Positions = Eigen::Matrix<Scalar, S::dim, Eigen::Dynamic>;
  static constexpr std::string_view name = "contact mechanics (paper §3)";

  /// Validates `params` (throws `std::invalid_argument`).
  explicit ContactMechanics(ContactParams params = {}) : params_(params) { params_.validate(); }

  /// The parameters.
  [[nodiscard]] const ContactParams& params() const { return params_; }
  /// Nodal contact force of the last exchange (full dofs, N); empty before the first.
  [[nodiscard]] const VectorX& last_nodal_force() const { return f_last_; }

  /// Throws `std::invalid_argument` when `ContactKick::before_drift` is asked of a fluid
  /// whose integrator does not carry a hook's velocity change into the drift and the
  /// end of the step (`kicks_in_hook`); called by `CoupledSystem` before any step.
  template <ContactFluid Fluid>
  void accept_fluid() const {
    if constexpr (!Fluid::IntegratorType::kicks_in_hook)
      if (params_.kick == ContactKick::before_drift)
        invalid("contact::ContactMechanics", "kick",
                detail::cat("be held_over_step with the fluid integrator ", Fluid::IntegratorType::name,
                            " (its velocity sequence drops a velocity change made in the step hook)"),
                "before_drift");
  }

  /// Makes room now for the largest contact problem `structure` can pose (every dof
  /// of its boundary nodes involved), so that the exchanges allocate nothing as the
  /// contact set grows and a long run's memory is set at its start:
  /// `reservation_bytes` (contact/reservation.hpp), about 8·(3·n·b + 1.5·f·b + 4·b²)
  /// bytes for n structure dofs, f free dofs and b boundary dofs (2.1 MB for the
  /// paper's 4 × 30 plate). Returns the bytes reserved. Optional: without it the
  /// storage grows to the largest set met.
  template <CoupledStructure Structure>
  std::size_t reserve(const Structure& structure) {
    const Index n_dofs = structure.num_dofs();
    std::vector<char> on_boundary(static_cast<std::size_t>(structure.num_nodes()), 0);
    boundary_facets_into<S::dim>(structure, facets_);
    for (const auto& e : facets_) {
      if constexpr (S::dim == 2) on_boundary[static_cast<std::size_t>(e.a)] = on_boundary[static_cast<std::size_t>(e.b)] = 1;
      else
        for (Index q : e.nodes) on_boundary[static_cast<std::size_t>(q)] = 1;
    }
    const Index b = S::dim * static_cast<Index>(std::count(on_boundary.begin(), on_boundary.end(), char(1)));
    auto& columns = columns_for(structure, n_dofs);
    columns.reserve(b);
    std::size_t bytes = static_cast<std::size_t>(n_dofs * b) * sizeof(Scalar);
    if constexpr (requires { structure.reserve_compliance_block(b); }) bytes += structure.reserve_compliance_block(b);
    bytes += solve_scratch_.reserve(n_dofs, b);
    return bytes;
  }

  /// One exchange (see the file comment). `load` is every other end-of-step load
  /// on the structure (full dofs, N). Throws `std::invalid_argument` when `load`
  /// has the wrong size, `std::runtime_error` (from the structure) on a failed solve.
  template <ContactFluid Fluid, CoupledStructure Structure>
  ExchangeRecord<S> exchange(Fluid& fluid, Structure& structure, Scalar dt, const VectorX& load) {
    const Index n_dofs = structure.num_dofs();
    if (load.size() != n_dofs)  // the message only on failure: this runs every step
      invalid("contact::ContactMechanics", "load.size()", detail::cat("equal num_dofs() = ", n_dofs), load.size());
    const Scalar dx = fluid.spacing();
    const SearchParams<Scalar> sp{.contact_radius = Scalar(params_.contact_radius) * dx,
                                  .margin = Scalar(params_.margin) * dx,
                                  .max_depth = Scalar(params_.max_depth) * dx};
    if (!search_ || search_->params().contact_radius != sp.contact_radius || search_->params().margin != sp.margin ||
        search_->params().max_depth != sp.max_depth)
      search_.emplace(sp);
    const bool kick = params_.kick == ContactKick::before_drift;
    // The particle's displacement per unit a_ext = λ n/m over the step: dt²/2 held, dt² as a kick.
    const Scalar response = kick ? Scalar(1) : Scalar(0.5);
    const SolveParams<Scalar> solve_params{.dt = dt, .particle_response = response,
                                           .max_iterations = params_.max_solver_iterations,
                                           .gap_tolerance = Scalar(1e-9) * dx};
    const Scalar pass_tol = Scalar(params_.pass_tolerance) * dx;
    if (f_last_.size() != n_dofs) f_last_ = VectorX::Zero(n_dofs);

    auto& pa = fluid.particles();
    const Index n = pa.size();
    auto a_ext = pa.a_ext();
    const auto mass = pa.m();

    ExchangeRecord<S> rec;
    VectorX f_used = f_last_;
    rec.displacement = structure.solve_step(load + f_used);

    // Predictions without any contact acceleration.
    // While the passes run, a_ext holds λ n/m of the contact particles in either mode;
    // predicted_position adds dt²/2 a_ext, a kick moves the particle twice that.
    a_ext.setZero();
    touched_.clear();
    const Scalar extra = (response - Scalar(0.5)) * dt * dt;
    auto predict = [&](Index i) -> Vector { return fluid.predicted_position(i, dt) + extra * a_ext.col(i); };
    xp_.resize(S::dim, n);
    SPHFEM_OMP_FOR
    for (Index i = 0; i < n; ++i) xp_.col(i) = fluid.predicted_position(i, dt);

    const Index n_nodes = structure.num_nodes();
    boundary_facets_into<S::dim>(structure, facets_);
    nodes_.resize(S::dim, n_nodes);
    auto search_now_into = [&](std::vector<Contact<S>>& found) {
      for (Index k = 0; k < n_nodes; ++k) nodes_.col(k) = structure.node_position(k);
      search_->build(nodes_, facets_);
      search_->find_into(xp_, found);
    };

    auto& columns = columns_for(structure, n_dofs);
    std::vector<Contact<S>>& contacts = contacts_;
    search_now_into(contacts);
    ContactSolution<S>& sol = solution_;
    sol.lambda.clear();
    bool solves_ok = true;
    for (;;) {
      Scalar min_gap = 0;
      for (const auto& c : contacts) min_gap = std::min(min_gap, c.gap);
      rec.predicted_min_gap = min_gap;
      rec.candidates = static_cast<Index>(contacts.size());
      const bool gaps_ok = min_gap >= -pass_tol;
      if ((rec.passes > 0 && gaps_ok) || (rec.passes == 0 && contacts.empty() && f_used.isZero(0)) ||
          rec.passes >= params_.max_passes) {
        rec.converged = gaps_ok && solves_ok;
        break;
      }
      // Shift the gaps by what is already applied, so that λ is the total force:
      // the particles' a_ext moved them by Δt²/2 a_ext, the structure carries f_used.
      const bool loaded = !f_used.isZero(0);
      VectorX cf;
      if (loaded) cf = columns.apply(f_used);
      for (auto& c : contacts) {
        Scalar shift = response * dt * dt * c.normal.dot(a_ext.col(c.particle));
        if (loaded) shift -= c.normal.dot(at_contact(c, cf));  // wᵀ C f_used
        c.gap -= shift;
      }
      solve_contacts_into<S>(contacts, mass, columns, solve_params, solve_scratch_, sol);
      contacts_solved_ = contacts;
      solves_ok = solves_ok && sol.converged;
      rec.solver_iterations += sol.iterations;
      ++rec.passes;
      // Apply: a_ext on the new contact set only (old ones are reset), then the structure.
      for (Index i : touched_) a_ext.col(i).setZero();
      std::vector<Index>& previous = previous_;
      previous.swap(touched_);
      touched_.clear();
      for (std::size_t k = 0; k < contacts.size(); ++k)
        if (sol.lambda[k] > Scalar(0)) {
          a_ext.col(contacts[k].particle) = sol.acceleration.col(static_cast<Index>(k));
          touched_.push_back(contacts[k].particle);
        }
      for (Index i : previous) xp_.col(i) = predict(i);
      for (Index i : touched_) xp_.col(i) = predict(i);
      f_used = sol.nodal_force;
      rec.displacement = structure.solve_step(load + f_used);
      search_now_into(contacts);
    }
    rec.nodal_force = f_used;
    rec.contacts = static_cast<Index>(touched_.size());
    last_.clear();
    if (params_.restitution < 1.0) {
      const auto id = pa.id();
      for (std::size_t k = 0; k < sol.lambda.size() && k < contacts_solved_.size(); ++k)
        if (sol.lambda[k] > Scalar(0)) {
          const Contact<S>& c = contacts_solved_[k];
          last_.push_back(Touch{id[c.particle], c});
        }
    }
    for (Index i : touched_) rec.force_on_fluid += mass[i] * a_ext.col(i);
    if (kick) {
      auto v = pa.v();
      for (Index i : touched_) {
        v.col(i) += dt * a_ext.col(i);
        a_ext.col(i).setZero();
      }
    }
    for (Index k = 0; k < n_nodes; ++k) rec.force_on_structure += f_used.template segment<S::dim>(S::dim * k);
    f_last_ = f_used;
    return rec;
  }

  /// After the fluid step and the structure's commit: with restitution e < 1,
  /// removes (1 − e) of each contact particle's separating normal velocity
  /// relative to the structure's contact point. Particles are found by id (the
  /// fluid may have reordered them).
  template <ContactFluid Fluid, CoupledStructure Structure>
  void finish(Fluid& fluid, const Structure& structure) {
    if (last_.empty()) return;
    auto& pa = fluid.particles();
    const auto id = pa.id();
    auto v = pa.v();
    Index max_id = 0;
    for (Index i = 0; i < pa.size(); ++i) max_id = std::max(max_id, id[i]);
    index_of_.assign(static_cast<std::size_t>(max_id) + 1, -1);
    for (Index i = 0; i < pa.size(); ++i) index_of_[static_cast<std::size_t>(id[i])] = i;
    const VectorX vs = structure.velocity();
    const Scalar keep = Scalar(params_.restitution);
    for (const Touch& t : last_) {
      if (t.id < 0 || t.id > max_id) continue;
      const Index i = index_of_[static_cast<std::size_t>(t.id)];
      if (i < 0) continue;
      const Vector vc = at_contact(t.contact, vs);
      const Vector& n = t.contact.normal;
      const Scalar vn = (v.col(i) - vc).dot(n);
      if (vn > Scalar(0)) v.col(i) -= (Scalar(1) - keep) * vn * n;
    }
    last_.clear();
  }

  /// Writes or reads (`Ar::loading`, sphfem/io/checkpoint.hpp) the nodal force of
  /// the last exchange, which the next exchange starts its passes from. The rest is
  /// rebuilt within each exchange (search, contact set, predictions) or cleared by
  /// `finish` (the restitution touches).
  template <class Ar>
  void serialize(Ar& ar) {
    ar(f_last_);
  }

 private:
  // The compliance cache, kept between exchanges with its storage (a step reuses
  // what the last one grew), pointed at `structure` and emptied.
  template <class Structure>
  auto& columns_for(const Structure& structure, Index n_dofs) {
    using Columns = ComplianceColumns<Scalar, StructureCompliance<Structure, VectorX>>;
    using Cache = std::optional<Columns>;
    auto* cache = std::any_cast<Cache>(&columns_cache_);
    if (!cache) cache = &columns_cache_.emplace<Cache>();
    if (!*cache || (*cache)->size() != n_dofs)
      cache->emplace(StructureCompliance<Structure, VectorX>{&structure}, n_dofs);
    else
      (*cache)->reset(StructureCompliance<Structure, VectorX>{&structure});
    return **cache;
  }

  struct Touch {
    Index id;           // the particle's id
    Contact<S> contact;  // where it touched (nodes, weights, normal)
  };
  ContactParams params_;
  std::vector<Contact<S>> contacts_solved_;
  std::vector<Touch> last_;
  std::vector<Index> index_of_;
  std::optional<BoundarySearch<S>> search_;
  std::vector<Facet<S::dim>> facets_;
  std::vector<Index> touched_, previous_;
  // Kept between exchanges so that a step reuses their storage: the contact set,
  // the solution, the solve's scratch and the compliance columns (a
  // std::optional<ComplianceColumns<…>> of the structure type `exchange` was called with).
  std::vector<Contact<S>> contacts_;
  ContactSolution<S> solution_;
  SolveScratch<Scalar> solve_scratch_;
  std::any columns_cache_;
  Positions xp_, nodes_;
  VectorX f_last_;
};

}  // namespace sphfem::contact
