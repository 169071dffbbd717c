#pragma once
/// \file
/// The dynamic structural solver: a `Structure` advanced in time by an
/// integrator policy with a damping policy. One step is
/// `begin_step(dt)` -> `solve_step(f_end)` (repeatable within the step, e.g. by
/// the contact coupling with updated loads) -> `commit()`.

#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <sphfem/core/error.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/fem/damping.hpp>
#include <sphfem/fem/damping/no_damping.hpp>
#include <sphfem/fem/energy.hpp>
#include <sphfem/fem/integrator.hpp>
#include <sphfem/fem/integrators/wilson_theta.hpp>
#include <sphfem/fem/newton.hpp>
#include <sphfem/fem/structure.hpp>

namespace sphfem::fem {

/// Solver options. The dynamic default is modified Newton (the step's first
/// tangent; small steps converge in one or two corrections), switching to full
/// Newton when that is slow.
struct SolverOptions {
  Newton newton{.full = false};  ///< equilibrium iterations of each step
};

namespace detail {
/// Damping matrix storage of an active damping model.
template <class Scalar>
struct DampingData {
  Eigen::SparseMatrix<Scalar> C;     ///< reduced damping matrix, N s/m
  Eigen::SparseMatrix<Scalar> Kmat;  ///< material tangent it is built from (nonlinear runs), N/m
  RayleighCoefficients coefficients;
  /// With coefficients per material group: α1 of each group (Kmat then holds
  /// Σ α1_g K_g) and `M0 = Σ α0_g M_g`, so that `C = M0 + Kmat`. Empty otherwise.
  std::vector<Scalar> alpha1_group;
  Eigen::SparseMatrix<Scalar> M0;    ///< Σ α0_g M_g (grouped damping only), kg/s
};
/// Nothing: what `NoDamping` stores (0 bytes with [[no_unique_address]]).
struct NoDampingData {};

/// X ← (P K Pᵀ)⁻¹ X with a sparse LDLᵀ factor, all columns at once: row-major X
/// (n × m, in the factor's ordering), column c zero above row `start[c]`, with
/// `start` ascending. The same operations per column, in the same order, as
/// `SimplicialLDLT::solve` (L solve, D⁻¹, Lᵀ solve), but each factor entry is
/// loaded once for all m columns and the inner loop runs along a row of X
/// (vectorised); the L solve of row i only touches the columns started by row i.
/// `X` is a row-major dense matrix or a `Map` of one.
template <class Scalar, class Factor, class Block>
void ldlt_solve_block(const Factor& ldlt, const std::vector<Index>& start, Block& X) {
  const auto& L = ldlt.matrixL().nestedExpression();
  const auto& d = ldlt.vectorD();
  const Index n = L.rows();
  const auto m = static_cast<Index>(start.size());
  Index begun = 0;  // columns with start ≤ i
  for (Index i = 0; i < n; ++i) {
    while (begun < m && start[static_cast<std::size_t>(begun)] <= i) ++begun;
    const Scalar* __restrict xi = X.row(i).data();
    for (typename std::decay_t<decltype(L)>::InnerIterator it(L, i); it; ++it) {
      if (it.index() <= i) continue;
      Scalar* __restrict xk = X.row(it.index()).data();
      const Scalar l = it.value();
      for (Index c = 0; c < begun; ++c) xk[c] -= xi[c] * l;
    }
  }
  for (Index i = 0; i < n; ++i) {
    const Scalar inv = Scalar(1) / d[i];
    Scalar* __restrict xi = X.row(i).data();
    for (Index c = 0; c < m; ++c) xi[c] = inv * xi[c];
  }
  for (Index i = n - 1; i >= 0; --i) {
    Scalar* __restrict xi = X.row(i).data();
    for (typename std::decay_t<decltype(L)>::InnerIterator it(L, i); it; ++it) {
      if (it.index() <= i) continue;
      const Scalar* __restrict xk = X.row(it.index()).data();
      const Scalar l = it.value();
      for (Index c = 0; c < m; ++c) xi[c] -= l * xk[c];
    }
  }
}
}  // namespace detail

/// Time integration of a structure. `S` space, `E` element, `I` integrator
/// (`WilsonTheta`, `Newmark`, `CentralDifference`), `D` damping (`NoDamping`,
/// `Rayleigh`, `RayleighModal`). Full dof vectors (size `dim * num_nodes`) carry
/// the state; constrained dofs hold their prescribed values (u) or zero (v, a, loads are ignored there).
template <SpaceLike S, Element E, TimeIntegrator I = WilsonTheta, DampingModel D = NoDamping>
class Solver {
 public:
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  using VectorX = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using SparseMatrix = Eigen::SparseMatrix<Scalar>;
  using MatrixX = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using DampingStorage = std::conditional_t<D::active, detail::DampingData<Scalar>, detail::NoDampingData>;

  /// Starts at rest in the prescribed configuration with zero committed load.
  /// Throws `std::invalid_argument` on bad integrator, damping or Newton settings, and
  /// on a structure with walls (`Structure::set_walls`) under an integrator whose
  /// `stability().walls` refuses them: central difference (the wall penalty's
  /// stiffness is not in its stability limit) and Newmark's non-dissipative average
  /// acceleration (gamma = 1/2).
  explicit Solver(Structure<S, E> structure, I integrator = {}, D damping = {}, SolverOptions options = {})
      : structure_(std::move(structure)), integrator_(integrator), damping_model_(damping), options_(options) {
    integrator_.validate();
    // A stiff penalty contact is far from resolved in time; an integrator without
    // numerical damping of the high modes pumps energy into it (measured: a cantilever
    // dropped on the floor gains 80 times the work done on it). Each integrator states
    // whether it accepts the walls (`StabilityFacts::walls`).
    if (structure_.walls()) {
      const WallRule w = integrator_.stability().walls;
      require(w.accepted, "fem::Solver", w.parameter, w.rule, w.got);
    }
    damping_model_.validate();
    options_.newton.validate();
    const Index nf = structure_.num_free();
    u_ = VectorX::Zero(nf);
    v_ = VectorX::Zero(nf);
    a_ = VectorX::Zero(nf);
    us_ = u_;
    u1_ = u_;
    v1_ = v_;
    a1_ = a_;
    f_n_ = VectorX::Zero(structure_.num_dofs());
    f_end_ = f_n_;
    u_full_ = structure_.prescribed();
    u1_full_ = u_full_;
    if constexpr (D::active) {
      auto omega = [this](int k) {
        if (omega_.size() < k) omega_ = structure_.natural_frequencies(std::min<Index>(std::max(k, 6), structure_.num_free()));
        return double(omega_[k - 1]);
      };
      damping_.C = structure_.pattern();
      const auto& groups = group_coefficients(damping_model_);
      if (groups.empty()) {
        damping_.coefficients = damping_model_.coefficients(omega);
        damping_.Kmat = structure_.initial_stiffness();
      } else {
        require(static_cast<Index>(groups.size()) == structure_.num_groups(), "fem::Solver", "damping groups",
                sphfem::detail::cat("hold one pair per material group (", structure_.num_groups(), ")"), groups.size());
        std::vector<Scalar> a0;
        for (const RayleighCoefficients& g : groups) {
          a0.push_back(Scalar(g.alpha0));
          damping_.alpha1_group.push_back(Scalar(g.alpha1));
        }
        damping_.M0 = structure_.group_weighted_mass(a0);
        damping_.Kmat = structure_.group_weighted_initial_stiffness(damping_.alpha1_group);
      }
      build_damping();
    }
    Khat_ = structure_.pattern();
    KT_ = structure_.initial_stiffness();
    ldlt_.analyzePattern(Khat_);
  }

  // ---- state ------------------------------------------------------------------
  /// The structure.
  [[nodiscard]] const Structure<S, E>& structure() const { return structure_; }
  /// The integrator policy.
  [[nodiscard]] const I& integrator() const { return integrator_; }
  /// Committed time, s.
  [[nodiscard]] double time() const { return t_; }
  /// Number of committed steps.
  [[nodiscard]] long long step_count() const { return step_; }
  /// Number of nodes.
  [[nodiscard]] Index num_nodes() const { return structure_.mesh().num_nodes(); }
  /// Number of dofs (size of every full vector).
  [[nodiscard]] Index num_dofs() const { return structure_.num_dofs(); }
  /// Committed displacement (full), m.
  [[nodiscard]] const VectorX& displacement() const { return u_full_; }
  /// Trial displacement at the end of the current step (full; = committed outside a step), m.
  [[nodiscard]] const VectorX& trial_displacement() const { return u1_full_; }
  /// Committed velocity (full), m/s.
  [[nodiscard]] VectorX velocity() const { return structure_.expand(v_, VectorX::Zero(num_dofs())); }
  /// Committed acceleration (full), m/s².
  [[nodiscard]] VectorX acceleration() const { return structure_.expand(a_, VectorX::Zero(num_dofs())); }
  /// Writes or reads (`Ar::loading`, sphfem/io/checkpoint.hpp) the integration state:
  /// the committed and trial vectors, loads, the energy bookkeeping (and the balance
  /// of the committed state it carries), time, step counts, the step size the
  /// factorisation belongs to, the effective stiffness `K^`, the tangent, the damping
  /// matrices, and the caches whose reuse a later step depends on. The factorisation
  /// itself is not archived: reading refactorises the archived `K^` (the same
  /// numbers, since the symbolic analysis comes from the same pattern), so a linear
  /// structure that reuses its factor for an unchanged Δt reuses the same one. Read
  /// into a solver built from the same structure, integrator and damping.
  template <class Ar>
  void serialize(Ar& ar) {
    ar(coef_, Khat_, KT_, u_, v_, a_, us_, u1_, v1_, a1_, fi_, r_, f_n_, f_end_, u_full_, u1_full_, energy_, strain_,
       strain_step_, strain_valid_, r_commit_, balance_valid_, t_, dt_, factor_dt_, step_, iterations_, stalled_steps_,
       in_step_, solved_, factorized_);
    if constexpr (D::active) ar(damping_.C, damping_.Kmat, damping_.coefficients);
    if constexpr (Ar::loading) {
      if (u_.size() != structure_.num_free() || u_full_.size() != num_dofs() || Khat_.rows() != structure_.num_free())
        ar.fail("its structure has another number of degrees of freedom than this scene's");
      if (factorized_) factorize();
    }
  }

  /// Committed external load (full), N.
  [[nodiscard]] const VectorX& load() const { return f_n_; }
  /// Current position of node `n`: reference + trial displacement, m.
  [[nodiscard]] Vector node_position(Index n) const {
    return structure_.mesh().node(n) + u1_full_.template segment<S::dim>(S::dim * n);
  }
  /// Trial displacement of node `n`, m.
  [[nodiscard]] Vector node_displacement(Index n) const { return u1_full_.template segment<S::dim>(S::dim * n); }
  /// The node nearest to `x` in the reference configuration.
  [[nodiscard]] Index nearest_node(const Vector& x) const { return structure_.mesh().nearest_node(x); }
  /// Boundary segments, counter-clockwise (outward normal of a -> b is (t_y, -t_x)).
  [[nodiscard]] const std::vector<Segment>& boundary_segments() const { return structure_.mesh().boundary_segments(); }
  /// Boundary faces (3-D), oriented outward (`fem::BoundaryFace`).
  [[nodiscard]] const std::vector<BoundaryFace>& boundary_faces() const { return structure_.mesh().boundary_faces(); }
  /// The `k` lowest natural angular frequencies (rad/s) of the constrained structure.
  [[nodiscard]] VectorX natural_frequencies(Index k) const { return structure_.natural_frequencies(k); }
  /// Rayleigh coefficients in use (zero for `NoDamping`, and with coefficients per
  /// material group, which the damping model holds).
  [[nodiscard]] RayleighCoefficients damping_coefficients() const {
    if constexpr (D::active) return damping_.coefficients;
    else return {};
  }
  /// Energies of the committed state, J.
  [[nodiscard]] Energy energy() const {
    Energy e = energy_;
    e.kinetic = 0.5 * double(v_.dot(structure_.mass() * v_));
    if (strain_step_ != step_ || !strain_valid_) {
      strain_ = double(structure_.strain_energy(u_full_));
      strain_step_ = step_;
      strain_valid_ = true;
    }
    e.strain = strain_;
    return e;
  }

  /// Replaces the committed external load (full, N), e.g. gravity or a load
  /// present from t = 0. Does not change the state.
  void set_load(const VectorX& f) {
    check_size(f, "set_load", "f");
    f_n_ = f;
    if (balance_valid_) r_commit_ = out_of_balance(u_full_, u_, a_, f_n_);
  }
  /// Sets the committed state (full vectors; constrained entries are ignored).
  void set_state(const VectorX& u, const VectorX& v, const VectorX& a) {
    check_size(u, "set_state", "u");
    check_size(v, "set_state", "v");
    check_size(a, "set_state", "a");
    u_ = structure_.restrict(u);
    v_ = structure_.restrict(v);
    a_ = structure_.restrict(a);
    u_full_ = structure_.expand(u_, structure_.prescribed());
    u1_full_ = u_full_;
    strain_valid_ = false;
    balance_valid_ = false;
    in_step_ = solved_ = false;
  }
  /// Sets displacement and velocity; the acceleration follows from equilibrium
  /// with the committed load: `M a = f - C v - f_int(u)`.
  void set_state(const VectorX& u, const VectorX& v) {
    set_state(u, v, VectorX::Zero(num_dofs()));
    VectorX rhs = structure_.restrict(f_n_) - internal_force_at(u_full_, u_, D::active, true);
    if constexpr (D::active) rhs -= damping_.C * v_;
    Eigen::SimplicialLDLT<SparseMatrix> m(structure_.mass());
    a_ = m.solve(rhs);
  }

  // ---- one step ---------------------------------------------------------------
  /// Starts a step of `dt` (s, > 0) from the committed state: the predictor, and
  /// the effective stiffness `K^` at the committed configuration, factorised
  /// (numerically; the symbolic analysis is done once). Linear structures
  /// refactorise only when `dt` changes.
  void begin_step(double dt) {
    require_positive(dt, "fem::Solver::begin_step", "dt");
    dt_ = dt;
    us_ = u_;
    u1_ = u_;
    v1_ = v_;
    a1_ = a_;
    u1_full_ = u_full_;
    if constexpr (I::explicit_scheme) {
      u1_ = u_ + dt * v_ + (dt * dt / 2) * a_;
      structure_.expand_into(u1_, structure_.prescribed(), u1_full_);
      const bool rebuild = D::active && structure_.options().nonlinear;  // C follows the configuration
      internal_force_into(u1_full_, u1_, rebuild, rebuild, nullptr, fi_);
      if (dt != factor_dt_ || rebuild) {
        Khat_ = structure_.mass();
        if constexpr (D::active) {
          const Scalar* c = damping_.C.valuePtr();
          for (Index i = 0; i < Khat_.nonZeros(); ++i) Khat_.valuePtr()[i] += Scalar(dt / 2) * c[i];
        }
        factorize();
        factor_dt_ = dt;
      }
    } else {
      coef_ = integrator_.coefficients(dt);
      if (structure_.options().nonlinear) {
        internal_force_into(u_full_, u_, true, true, nullptr, fi_);
        build_khat();
        factorize();
        factor_dt_ = -1;
      } else {
        fi_.noalias() = structure_.initial_stiffness() * u_;
        if (dt != factor_dt_) {
          KT_ = structure_.initial_stiffness();
          build_khat();
          factorize();
          factor_dt_ = dt;
        }
      }
    }
    in_step_ = true;
    solved_ = false;
  }

  /// Solves the current step for the full external load `f_end` (N) at the end of
  /// the step (Wilson-θ extrapolates to `t + theta dt` from the committed load)
  /// and returns the trial end-of-step displacement (full, m). May be called again
  /// with other loads within the same step; each call starts from the committed
  /// state (Newton restarts from the latest trial, which only saves iterations).
  /// Throws `std::runtime_error` naming step and time when an element inverts,
  /// Newton fails or the state is not finite.
  const VectorX& solve_step(const VectorX& f_end) {
    require(in_step_, "fem::Solver::solve_step", "begin_step", "be called first", "no step begun");
    check_size(f_end, "solve_step", "f_end");
    f_end_ = f_end;
    if constexpr (I::explicit_scheme) {
      VectorX rhs = structure_.restrict(f_end) - fi_;
      if constexpr (D::active) rhs -= damping_.C * (v_ + (dt_ / 2) * a_);
      a1_ = ldlt_.solve(rhs);
      v1_ = v_ + (dt_ / 2) * (a_ + a1_);
    } else {
      solve_implicit();
    }
    if (!u1_.allFinite() || !v1_.allFinite() || !a1_.allFinite())
      fail("the state is not finite (unstable step?)");
    structure_.expand_into(u1_, structure_.prescribed(), u1_full_);
    solved_ = true;
    return u1_full_;
  }

  /// Linearised change of the end-of-step displacement per change `df` of the
  /// end-of-step load (full vectors), with the latest factorisation:
  /// Wilson-θ `K^-1 df / theta²`, Newmark `K^-1 df`, central difference zero (the
  /// explicit end-of-step displacement does not depend on the end-of-step load).
  /// Constrained dofs return 0.
  [[nodiscard]] VectorX compliance(const VectorX& df) const {
    check_size(df, "compliance", "df");
    const VectorX zero = VectorX::Zero(num_dofs());
    if constexpr (I::explicit_scheme) return zero;
    else {
      require(factorized_, "fem::Solver::compliance", "begin_step", "be called first", "no factorisation yet");
      const VectorX x = ldlt_.solve(structure_.restrict(df)) * (coef_.theta * coef_.end_per_point);
      VectorX out = structure_.expand(x, zero);
      return out;
    }
  }

  /// `compliance` of the unit loads at the full dofs `dofs` (each in [0, num_dofs())),
  /// all at once: column j of the result (num_dofs() × dofs.size(), m/N) is
  /// `compliance(e_dofs[j])`, to round-off (the same operations per column). A
  /// contact solve needs one column per involved dof; one blocked solve loads the
  /// factor once for all of them, and runs on two threads (if allowed) for 16 or more columns.
  /// Throws `std::invalid_argument` on a dof out of range.
  [[nodiscard]] MatrixX compliance_columns(const std::vector<Index>& dofs) const {
    MatrixX out(num_dofs(), static_cast<Index>(dofs.size()));
    compliance_columns_into(dofs, out);
    return out;
  }
  /// `compliance_columns(dofs)` written into `out` (num_dofs() × dofs.size(), m/N),
  /// with no heap allocation once the solver's scratch has grown to the largest
  /// block asked for: what a contact solve calls every step. Not to be called
  /// concurrently on one solver (the scratch is shared). Throws
  /// `std::invalid_argument` on a dof out of range or a wrong size of `out`.
  void compliance_columns_into(const std::vector<Index>& dofs, Eigen::Ref<MatrixX> out) const {
    for (Index d : dofs)
      if (d < 0 || d >= num_dofs())
        invalid("fem::Solver::compliance_columns", "dof", sphfem::detail::cat("lie in [0, ", num_dofs(), ")"), d);
    check_block("fem::Solver::compliance_columns_into", out, static_cast<Index>(dofs.size()));
    blocked_compliance("compliance_columns", static_cast<Index>(dofs.size()),
                       [&](Index j, auto&& put) { put(dofs[static_cast<std::size_t>(j)], Scalar(1)); }, out);
  }
  /// Makes room now for blocked compliance solves of up to `m` loads (num_free() × m
  /// values, and half that for the second thread's share, written, so resident), so
  /// that later ones allocate nothing. Returns the bytes reserved.
  std::size_t reserve_compliance_block(Index m) const {
    const auto n = static_cast<std::size_t>(structure_.num_free());
    const std::size_t sizes[2] = {n * static_cast<std::size_t>(m), n * static_cast<std::size_t>((m + 1) / 2)};
    for (int part = 0; part < 2; ++part)
      if (block_.parts[part].x.size() < sizes[part]) block_.parts[part].x.resize(sizes[part]);
    return (sizes[0] + sizes[1]) * sizeof(Scalar);
  }
  /// `compliance` of each column of `df` (num_dofs() × m, N), all at once (see
  /// `compliance_columns`): the response to a few loads with few nonzeros each, as
  /// a contact's two nodes carry. Throws `std::invalid_argument` on a wrong row count.
  [[nodiscard]] MatrixX compliance_block(const MatrixX& df) const {
    MatrixX out(num_dofs(), df.cols());
    compliance_block_into(df, out);
    return out;
  }
  /// `compliance_block(df)` written into `out` (num_dofs() × df.cols()), allocation-free
  /// as `compliance_columns_into` is, and like it not to be called concurrently.
  /// Throws `std::invalid_argument` on a wrong row count of `df` or a wrong size of `out`.
  void compliance_block_into(const Eigen::Ref<const MatrixX>& df, Eigen::Ref<MatrixX> out) const {
    if (df.rows() != num_dofs())
      invalid("fem::Solver::compliance_block", "df.rows()", sphfem::detail::cat("equal num_dofs() = ", num_dofs()), df.rows());
    check_block("fem::Solver::compliance_block_into", out, df.cols());
    blocked_compliance("compliance_block", df.cols(), [&](Index j, auto&& put) {
      for (Index d = 0; d < df.rows(); ++d)
        if (df(d, j) != Scalar(0)) put(d, df(d, j));
    }, out);
  }

  /// Accepts the trial state: advances time and the energy bookkeeping (external
  /// work with the committed loads at both ends of the step).
  void commit() {
    require(solved_, "fem::Solver::commit", "solve_step", "be called first", "no solved step");
    if (!balance_valid_) {  // the committed state's out-of-balance force and energy, once per start
      r_commit_ = out_of_balance(u_full_, u_, a_, f_n_);
      energy_.initial = 0.5 * double(v_.dot(structure_.mass() * v_)) + double(structure_.strain_energy(u_full_));
      balance_valid_ = true;
    }
    energy_.step_external_work = 0.5 * double((u1_full_ - u_full_).dot(f_n_ + f_end_));
    energy_.external_work += energy_.step_external_work;
    energy_.step_dissipated = 0;
    VectorX& du = work_.du;
    du = u1_ - u_;
    if constexpr (D::active) {
      work_.sum = v_ + v1_;
      work_.product.noalias() = damping_.C * work_.sum;
      energy_.step_dissipated = 0.5 * double(du.dot(work_.product));
      energy_.dissipated += energy_.step_dissipated;
    }
    {
      const auto& M = structure_.mass();
      VectorX& r1 = work_.r1;
      out_of_balance_into(u1_full_, u1_, a1_, f_end_, r1);
      work_.product.noalias() = M * v1_;
      const Scalar ke1 = v1_.dot(work_.product);
      work_.product.noalias() = M * v_;
      const double dke = 0.5 * double(ke1 - v_.dot(work_.product));
      work_.sum = a_ + a1_;
      work_.product.noalias() = M * work_.sum;
      // Δu·(r_n + r_{n+1})/2 with both damping forces from this step's C: Δu·(q_n + q_{n+1})/2 − dD.
      energy_.step_algorithmic = 0.5 * double(du.dot(work_.product)) + 0.5 * double(du.dot(r_commit_ + r1)) -
                                 energy_.step_dissipated - dke;
      energy_.algorithmic += energy_.step_algorithmic;
      r_commit_.swap(r1);
    }
    u_ = u1_;
    v_ = v1_;
    a_ = a1_;
    u_full_ = u1_full_;
    f_n_ = f_end_;
    t_ += dt_;
    ++step_;
    in_step_ = solved_ = false;
  }

  /// Convenience: `begin_step(dt)`, `solve_step(f_end)`, `commit()`.
  void step(double dt, const VectorX& f_end) {
    begin_step(dt);
    solve_step(f_end);
    commit();
  }

  /// Equilibrium iterations used by the last `solve_step`.
  [[nodiscard]] int last_iterations() const { return iterations_; }
  /// Steps accepted with a stalled Newton residual (below `Newton::stall_factor` ×
  /// `force_tol` of the force scale after `max_iterations`), since construction.
  [[nodiscard]] long long stalled_steps() const { return stalled_steps_; }
  /// The current effective stiffness `K^` (reduced; the last one factorised).
  [[nodiscard]] const SparseMatrix& effective_stiffness() const { return Khat_; }
  /// Residual of the equation of motion at the solution point after the last solve (reduced), N.
  [[nodiscard]] const VectorX& residual() const { return r_; }

 private:
  // Runs for every solve and every compliance column of a contact solve: the message
  // is formatted only when the size is wrong.
  void check_size(const VectorX& x, const char* fn, const char* name) const {
    if (x.size() != num_dofs())
      invalid(sphfem::detail::cat("fem::Solver::", fn), name, sphfem::detail::cat("have num_dofs() = ", num_dofs(), " entries"),
              x.size());
  }
  [[noreturn]] void fail(const std::string& what) const { run_failure("fem::Solver", step_ + 1, t_ + dt_, what); }

  // Reduced internal force at `full`; with `tangent`, also the tangent into KT_;
  // with `damping` (nonlinear, active damping), the damping matrix at `full` too.
  // `inverted` (optional) receives an inverted element instead of failing on it.
  VectorX internal_force_at(const VectorX& full, const VectorX& reduced, bool tangent, bool damping = false,
                            Inversion* inverted = nullptr) {
    VectorX out;
    internal_force_into(full, reduced, tangent, damping, inverted, out);
    return out;
  }
  // The same into `out` (reduced; left as it is when `inverted` receives an element).
  void internal_force_into(const VectorX& full, const VectorX& reduced, bool tangent, bool damping, Inversion* inverted,
                           VectorX& out) {
    if (!structure_.options().nonlinear) {
      out.noalias() = structure_.initial_stiffness() * reduced;
      return;
    }
    VectorX& f = work_.f_full;
    Scalar w;
    SparseMatrix* Kmat = nullptr;
    if constexpr (D::active) Kmat = damping ? &damping_.Kmat : nullptr;
    else (void)damping;
    const Scalar* kw = nullptr;
    if constexpr (D::active) kw = damping_.alpha1_group.empty() ? nullptr : damping_.alpha1_group.data();
    const Inversion bad = tangent ? structure_.template assemble<true>(full, f, w, &KT_, Kmat, kw)
                                  : structure_.template assemble<false>(full, f, w, nullptr);
    if (bad && inverted) {
      *inverted = bad;
      return;
    }
    if (bad) fail(sphfem::detail::cat("element ", bad.element, " inverted (det F = ", bad.det_F, ")"));
    if constexpr (D::active)
      if (tangent && damping) build_damping();
    structure_.restrict_into(f, out);
  }
  // q = f − M a − f_int(u) of a state (reduced), for the energy balance: the
  // out-of-balance force r = q − C v without its damping part, which commit takes
  // from the step's own C at both ends (a configuration-dependent C changes at
  // every begin_step).
  VectorX out_of_balance(const VectorX& full, const VectorX& u, const VectorX& a, const VectorX& f) {
    VectorX out;
    out_of_balance_into(full, u, a, f, out);
    return out;
  }
  // The same into `out`, with the same operations: (f − M a) − f_int entry by entry.
  void out_of_balance_into(const VectorX& full, const VectorX& u, const VectorX& a, const VectorX& f, VectorX& out) {
    structure_.restrict_into(f, out);
    work_.product.noalias() = structure_.mass() * a;
    out -= work_.product;
    internal_force_into(full, u, false, false, nullptr, work_.fi);
    out -= work_.fi;
  }
  // C = alpha0 M + alpha1 Kmat on the shared pattern (grouped: M0 + Kmat, the
  // coefficients being in both already).
  void build_damping() {
    if constexpr (D::active) {
      const Scalar* k = damping_.Kmat.valuePtr();
      Scalar* c = damping_.C.valuePtr();
      if (!damping_.alpha1_group.empty()) {
        const Scalar* m0 = damping_.M0.valuePtr();
        for (Index i = 0; i < damping_.C.nonZeros(); ++i) c[i] = m0[i] + k[i];
        return;
      }
      const Scalar a0 = Scalar(damping_.coefficients.alpha0), a1 = Scalar(damping_.coefficients.alpha1);
      const Scalar* m = structure_.mass().valuePtr();
      for (Index i = 0; i < damping_.C.nonZeros(); ++i) c[i] = a0 * m[i] + a1 * k[i];
    }
  }
  void build_khat() {
    const Scalar* k = KT_.valuePtr();
    const Scalar* m = structure_.mass().valuePtr();
    Scalar* h = Khat_.valuePtr();
    const Index nnz = Khat_.nonZeros();
    const Scalar ca = Scalar(coef_.a_u);
    for (Index i = 0; i < nnz; ++i) h[i] = k[i] + ca * m[i];
    if constexpr (D::active) {
      // M, K0 and C are copies of one pattern, so their value arrays line up.
      const Scalar* c = damping_.C.valuePtr();
      const Scalar cv = Scalar(coef_.v_u);
      for (Index i = 0; i < nnz; ++i) h[i] += cv * c[i];
    }
  }
  // The blocked solve behind compliance_columns / compliance_block: `fill(j, put)`
  // calls put(full dof, value) for the nonzeros of load j.
  void check_block(const char* where, const Eigen::Ref<MatrixX>& out, Index m) const {
    if (out.rows() != num_dofs() || out.cols() != m)
      invalid(where, "out size", sphfem::detail::cat("be num_dofs() × loads = ", num_dofs(), " × ", m),
              sphfem::detail::cat(out.rows(), " × ", out.cols()));
  }
  // The blocked solve behind compliance_columns / compliance_block: `fill(j, put)`
  // calls put(full dof, value) for the nonzeros of load j; the responses go to
  // `out` (num_dofs() × m). Its vectors live in `block_`, which keeps its capacity,
  // so that a contact solve called every step does not churn the heap.
  template <class Fill>
  void blocked_compliance(const char* fn, Index m, Fill&& fill, Eigen::Ref<MatrixX> out) const {
    out.setZero();
    if constexpr (!I::explicit_scheme) {
      if (!factorized_)
        require(false, sphfem::detail::cat("fem::Solver::", fn), "begin_step", "be called first", "no factorisation yet");
      const auto& perm = ldlt_.permutationP().indices();
      auto row_of = [&](Index q) { return perm.size() ? Index(perm[q]) : q; };
      // Loads with a free entry, ordered by where their first entry lands in the factor's ordering.
      BlockScratch& w = block_;
      w.entries.clear();
      w.entry_begin.assign(1, 0);
      w.order.clear();  // (first permuted row, load)
      for (Index j = 0; j < m; ++j) {
        const std::size_t begin = w.entries.size();
        fill(j, [&](Index dof, Scalar v) {
          const Index q = structure_.free_index(dof);
          if (q >= 0) w.entries.emplace_back(row_of(q), v);
        });
        w.entry_begin.push_back(w.entries.size());
        if (w.entries.size() == begin) continue;
        Index first = w.entries[begin].first;
        for (std::size_t e = begin; e < w.entries.size(); ++e) first = std::min(first, w.entries[e].first);
        w.order.emplace_back(first, j);
      }
      std::sort(w.order.begin(), w.order.end());
      const auto mf = static_cast<Index>(w.order.size());
      const Scalar scale = Scalar(coef_.theta * coef_.end_per_point);
      const Index n = structure_.num_free();
      // Interleaved halves (both start as early), never more threads than the caller allows.
      const int parts = mf >= 16 ? std::min(2, num_threads()) : 1;
      for (int part = 0; part < parts; ++part) {  // sized here, on one thread: the parts only fill them
        PartScratch& ps = w.parts[static_cast<std::size_t>(part)];
        ps.start.clear();
        ps.column.clear();
        for (Index c = part; c < mf; c += parts) {
          ps.start.push_back(w.order[static_cast<std::size_t>(c)].first);
          ps.column.push_back(w.order[static_cast<std::size_t>(c)].second);
        }
        const std::size_t need = static_cast<std::size_t>(n) * ps.column.size();
        if (ps.x.size() < need) ps.x.resize(need);
      }
      SPHFEM_PRAGMA(omp parallel for schedule(static, 1) num_threads(parts) if (parts > 1))
      for (int part = 0; part < parts; ++part) {
        PartScratch& ps = w.parts[static_cast<std::size_t>(part)];
        const auto mc = static_cast<Index>(ps.column.size());
        Eigen::Map<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> X(ps.x.data(), n, mc);
        X.setZero();
        for (Index c = 0; c < mc; ++c) {
          const auto j = static_cast<std::size_t>(ps.column[static_cast<std::size_t>(c)]);
          for (std::size_t e = w.entry_begin[j]; e < w.entry_begin[j + 1]; ++e) X(w.entries[e].first, c) += w.entries[e].second;
        }
        detail::ldlt_solve_block<Scalar>(ldlt_, ps.start, X);
        for (Index dof = 0; dof < num_dofs(); ++dof) {
          const Index q = structure_.free_index(dof);
          if (q < 0) continue;
          const Index row = row_of(q);
          for (Index c = 0; c < mc; ++c) out(dof, ps.column[static_cast<std::size_t>(c)]) = X(row, c) * scale;
        }
      }
    } else {
      (void)fn, (void)m, (void)fill;
    }
  }
  void factorize() {
    ldlt_.factorize(Khat_);
    if (ldlt_.info() != Eigen::Success) fail("effective stiffness could not be factorised");
    factorized_ = true;
  }
  void solve_implicit() {
    const Newton& nw = options_.newton;
    const bool nonlinear = structure_.options().nonlinear;
    work_.full = f_n_ + Scalar(coef_.theta) * (f_end_ - f_n_);
    VectorX& fs = work_.fs;
    structure_.restrict_into(work_.full, fs);
    // The force scale and the correction size only steer Newton: a linear structure's
    // single correction needs neither (nor the per-iteration finiteness check, which
    // the end-of-step state check covers).
    const Scalar fs_max = nonlinear && fs.size() ? fs.cwiseAbs().maxCoeff() : Scalar(0);
    const auto& M = structure_.mass();
    VectorX& as = work_.as;
    VectorX& vs = work_.vs;
    VectorX& d = work_.d;
    VectorX& du = work_.du;
    VectorX& Ma = work_.product;
    Scalar last = 0;
    iterations_ = 0;
    for (int it = 0;; ++it) {
      const bool tangent = nonlinear && (nw.full || it >= nw.modified_iterations);
      if (it > 0) {
        // A linear structure needs no full-vector expansion for K0 us.
        if (nonlinear) {
          // A correction that inverts an element (Newton overshooting a soft,
          // strongly compressed plate) is halved, up to 10 times, before the step fails.
          for (int cut = 0;; ++cut) {
            Inversion bad;
            structure_.expand_into(us_, structure_.prescribed(), work_.full);
            internal_force_into(work_.full, us_, tangent, false, &bad, fi_);
            if (!bad) break;
            if (cut == 10)
              fail(sphfem::detail::cat("element ", bad.element, " inverted (det F = ", bad.det_F,
                                       ") even with the last Newton correction cut to 2^-10"));
            d *= Scalar(0.5);
            us_ -= d;
          }
        } else {
          fi_.noalias() = structure_.initial_stiffness() * us_;
        }
      }
      du = us_ - u_;
      as = Scalar(coef_.a_u) * du + Scalar(coef_.a_v) * v_ + Scalar(coef_.a_a) * a_;
      Ma.noalias() = M * as;
      r_ = fs - Ma - fi_;
      if constexpr (D::active) {  // the velocity at the solution point only matters with damping
        vs = Scalar(coef_.v_u) * du + Scalar(coef_.v_v) * v_ + Scalar(coef_.v_a) * a_;
        work_.cv.noalias() = damping_.C * vs;
        r_ -= work_.cv;
      }
      if (!nonlinear && it == 1) break;  // linear: one correction is exact
      Scalar scale = 0, dtol = 0;
      if (nonlinear && r_.size()) {
        scale = std::max({fs_max, fi_.cwiseAbs().maxCoeff(), Ma.cwiseAbs().maxCoeff()});
        dtol = std::max(Scalar(nw.displacement_tol) * du.cwiseAbs().maxCoeff(), Scalar(1e-15) * structure_.size());
        if (r_.cwiseAbs().maxCoeff() <= Scalar(nw.force_tol) * scale && last <= dtol) break;
      }
      if (!r_.size()) break;
      if (it >= nw.max_iterations) {
        const Scalar res = r_.cwiseAbs().maxCoeff();
        if (res <= Scalar(nw.stall_factor * nw.force_tol) * scale) {  // stalled at round-off: accept, count
          ++stalled_steps_;
          break;
        }
        fail(sphfem::detail::cat("Newton did not converge in ", nw.max_iterations, " iterations (residual ", res,
                                 " N, force scale ", scale, " N, last correction ", last, " m, displacement tolerance ",
                                 dtol, " m)"));
      }
      if (it > 0 && tangent) {
        build_khat();
        factorize();
      }
      d = ldlt_.solve(r_);
      us_ += d;
      if (nonlinear) {
        last = d.cwiseAbs().maxCoeff();
        if (!us_.allFinite()) fail("the displacement is not finite");
      }
      ++iterations_;
    }
    integrator_.finish(dt_, u_, v_, a_, us_, as, u1_, v1_, a1_);
  }

  Structure<S, E> structure_;
  I integrator_;
  [[no_unique_address]] D damping_model_;
  SolverOptions options_;
  [[no_unique_address]] DampingStorage damping_;
  ImplicitCoefficients coef_;
  SparseMatrix Khat_, KT_;
  Eigen::SimplicialLDLT<SparseMatrix> ldlt_;
  VectorX u_, v_, a_;           // committed, reduced
  VectorX us_, u1_, v1_, a1_;   // trial: solution point and end of step, reduced
  VectorX fi_, r_;              // internal force at us_ (reduced), residual
  VectorX f_n_, f_end_;         // committed and trial end loads, full
  VectorX u_full_, u1_full_;    // committed and trial displacement, full
  mutable VectorX omega_;
  // Vectors of the step's arithmetic, kept so that a step does not allocate them anew.
  struct StepWork {
    VectorX full, f_full;               // full-dof scratch, the assembled internal force (full)
    VectorX fs, as, vs, d, du, cv, fi;  // reduced
    VectorX product, sum, r1;           // reduced
  };
  StepWork work_;
  // Scratch of blocked_compliance; per part of its two-thread split.
  struct PartScratch {
    std::vector<Index> start, column;
    std::vector<Scalar> x;
  };
  struct BlockScratch {
    std::vector<std::pair<Index, Scalar>> entries;  // (permuted row, value), load by load
    std::vector<std::size_t> entry_begin;           // load j's entries: [entry_begin[j], entry_begin[j + 1])
    std::vector<std::pair<Index, Index>> order;     // (first permuted row, load)
    std::array<PartScratch, 2> parts;
  };
  mutable BlockScratch block_;
  Energy energy_;
  mutable double strain_ = 0;
  mutable long long strain_step_ = -1;
  mutable bool strain_valid_ = false;
  VectorX r_commit_;            // out_of_balance of the committed state (reduced)
  bool balance_valid_ = false;  // r_commit_ and energy_.initial are set
  double t_ = 0, dt_ = 0, factor_dt_ = -1;
  long long step_ = 0;
  int iterations_ = 0;
  long long stalled_steps_ = 0;
  bool in_step_ = false, solved_ = false, factorized_ = false;
};

}  // namespace sphfem::fem
