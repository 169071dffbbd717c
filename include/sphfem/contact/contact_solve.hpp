#pragma once
/// \file
/// Contact solve (paper eq. 15-22, METHOD.md §3): the saddle-point system
///
///     [ K̂_s   0     G_sᵀ ] [Δu_s]   [ R − F ]
///     [ 0     M̂_p   G_pᵀ ] [Δu_p] = [   0   ]      M̂_p = m_p / (c Δt²)
///     [ G_s   G_p   0    ] [ λ  ]   [  −g   ]
///
/// eliminated to its Schur complement in λ:  S λ = −g,  S = D + Wᵀ C W, where
/// D = diag(c Δt²/m_p) is the particles' response (one contact per particle; c =
/// `SolveParams::particle_response`: 1/2 for the paper's force held over the step),
/// C = K̂_s⁻¹ the structure's end-of-step compliance and column k of W carries
/// −(1 − ξ_k) n_k at node A and −ξ_k n_k at node B (eq. 16-17). Two equivalent
/// forms of each active-set solve, never a dense inverse of the whole structure:
/// with fewer candidate contacts than involved dofs (a plate's face), S_AA itself,
/// from the structure's response C w_k to each active contact's load (one blocked
/// compliance call for the contacts that become active); otherwise, with y = C W λ
/// (the structure's displacement at the involved dofs), (I + C_II G) y =
/// C_II W D⁻¹(−g), G = W D⁻¹ Wᵀ, a system the size of the involved dofs, and
/// λ = D⁻¹(−g − Wᵀ y), from one compliance column per involved dof (cached, see
/// `ComplianceColumns`). `SolveParams::form` can force either. Compressive
/// forces only: an active-set loop drops tensile contacts and adds newly violated
/// ones; projected Gauss-Seidel on the same operator is the bounded fallback.

#include <algorithm>
#include <cmath>
#include <new>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <sphfem/contact/contact_point.hpp>
#include <sphfem/core/error.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::contact {

/// The usual dof numbering: node n, axis k → D·n + k.
template <int D>
struct InterleavedDofs {
  /// Global dof of `node`'s component `k`.
  [[nodiscard]] Index operator()(Index node, int k) const { return D * node + k; }
};

/// Lazily computed, cached columns of the structure's end-of-step compliance
/// C = ∂u(t+Δt)/∂f(t+Δt). `compliance(df)` maps a full-dof force vector (N) to
/// the full-dof displacement response (m). Clear the cache whenever the
/// structure's effective stiffness changes (each step); the storage is kept, so a
/// cache that lives as long as the run allocates nothing once it has held its
/// largest set of columns.
template <class Scalar, class Compliance>
class ComplianceColumns {
 public:
  using VectorX = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using MatrixX = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  /// A cached column (m/N), valid until the cache next adds or forgets columns.
  using Column = Eigen::Map<const VectorX>;

  /// `n_dofs` > 0: length of the structure's full dof vector.
  ComplianceColumns(Compliance compliance, Index n_dofs) : compliance_(std::move(compliance)), n_dofs_(n_dofs) {
    require_positive(n_dofs, "contact::ComplianceColumns", "n_dofs");
    slot_.assign(static_cast<std::size_t>(n_dofs), -1);
  }

  /// Number of structure dofs.
  [[nodiscard]] Index size() const { return n_dofs_; }
  /// Compliance calls made since construction (for tests and benchmarks).
  [[nodiscard]] Index calls() const { return calls_; }
  /// Makes room for `columns` cached columns now (num_dofs() × columns values,
  /// written, so resident), so that filling them later allocates nothing.
  void reserve(Index columns) {
    grow(columns);
  }
  /// Forgets every cached column (call after the structure's K̂ changed); keeps the storage.
  void clear() {
    for (Index d : cached_) slot_[static_cast<std::size_t>(d)] = -1;
    cached_.clear();
    count_ = 0;
  }
  /// Forgets every cached column and answers from `compliance` from now on (a
  /// structure of the same number of dofs, after its K̂ changed); keeps the storage.
  void reset(Compliance compliance) {
    compliance_ = std::move(compliance);
    clear();
  }

  /// Column `dof` of C: the response to a unit force at `dof`.
  [[nodiscard]] Column column(Index dof) {
    SPHFEM_ASSERT(dof >= 0 && dof < n_dofs_);
    Index& s = slot_[static_cast<std::size_t>(dof)];
    if (s < 0) {
      VectorX e = VectorX::Zero(n_dofs_);
      e[dof] = Scalar(1);
      VectorX c = compliance_(e);
      ++calls_;
      if (c.size() != n_dofs_)
        invalid("contact::ComplianceColumns", "compliance(df).size()", detail::cat("equal n_dofs = ", n_dofs_), c.size());
      grow(count_ + 1);
      slot(count_) = c;
      s = count_++;
      cached_.push_back(dof);
    }
    return Column(store_.data() + static_cast<std::size_t>(s) * static_cast<std::size_t>(n_dofs_), n_dofs_);
  }

  /// Computes the missing columns among `dofs`: with one blocked call
  /// `compliance.columns_into(dofs, block)` or `compliance.columns(dofs)` (a matrix,
  /// one column per dof) where the compliance has it, else one call per column, in
  /// parallel when there are many (the compliance must then be safe to call
  /// concurrently, as a const solve with a stored factorisation is). Results do not
  /// depend on the thread count.
  void prefetch(const std::vector<Index>& dofs) {
    missing_.clear();
    for (Index d : dofs)
      if (slot_[static_cast<std::size_t>(d)] < 0) missing_.push_back(d);
    const auto m = static_cast<Index>(missing_.size());
    if (m == 0) return;
    grow(count_ + m);
    Eigen::Map<MatrixX> block(store_.data() + static_cast<std::size_t>(count_) * static_cast<std::size_t>(n_dofs_), n_dofs_, m);
    if constexpr (requires { compliance_.columns_into(missing_, block); }) {
      compliance_.columns_into(missing_, block);
    } else if constexpr (requires { compliance_.columns(missing_); }) {
      const auto computed = compliance_.columns(missing_);
      if (computed.rows() != n_dofs_ || computed.cols() != m)
        invalid("contact::ComplianceColumns", "compliance.columns(dofs) size",
                detail::cat("be n_dofs × dofs.size() = ", n_dofs_, " × ", m), detail::cat(computed.rows(), " × ", computed.cols()));
      block = computed;
    } else {
      bool sizes_ok = true;
      SPHFEM_PRAGMA(omp parallel for schedule(static) if (m >= 8) reduction(&& : sizes_ok))
      for (Index k = 0; k < m; ++k) {
        VectorX e = VectorX::Zero(n_dofs_);
        e[missing_[static_cast<std::size_t>(k)]] = Scalar(1);
        const VectorX c = compliance_(e);
        if (c.size() == n_dofs_) block.col(k) = c;
        else sizes_ok = false;
      }
      if (!sizes_ok) invalid("contact::ComplianceColumns", "compliance(df).size()", detail::cat("equal n_dofs = ", n_dofs_), "another size");
    }
    for (Index k = 0; k < m; ++k) {
      ++calls_;
      slot_[static_cast<std::size_t>(missing_[static_cast<std::size_t>(k)])] = count_ + k;
      cached_.push_back(missing_[static_cast<std::size_t>(k)]);
    }
    count_ += m;
  }

  /// C·f for a full-dof force (one direct compliance call, not cached).
  [[nodiscard]] VectorX apply(const VectorX& f) {
    ++calls_;
    return compliance_(f);
  }

  /// C·F for the columns of F (full dofs × m, not cached) into `out` (full dofs × m):
  /// one blocked call `compliance.block_into(F, out)` or `compliance.block(F)` where
  /// the compliance has it, else one call per column (in parallel when there are
  /// many, as in `prefetch`).
  template <class Out>
  void apply_block(const Eigen::Ref<const MatrixX>& F, Out&& out) {
    const Index m = F.cols();
    calls_ += m;
    if (out.rows() != n_dofs_ || out.cols() != m)
      invalid("contact::ComplianceColumns", "apply_block out size", detail::cat("be n_dofs × F.cols() = ", n_dofs_, " × ", m),
              detail::cat(out.rows(), " × ", out.cols()));
    if constexpr (requires { compliance_.block_into(F, out); }) {
      compliance_.block_into(F, out);
    } else if constexpr (requires { compliance_.block(F); }) {
      const auto computed = compliance_.block(F);
      if (computed.rows() != n_dofs_ || computed.cols() != m)
        invalid("contact::ComplianceColumns", "compliance.block(F) size", detail::cat("be n_dofs × F.cols() = ", n_dofs_, " × ", m),
                detail::cat(computed.rows(), " × ", computed.cols()));
      out = computed;
    } else {
      bool sizes_ok = true;
      SPHFEM_PRAGMA(omp parallel for schedule(static) if (m >= 8) reduction(&& : sizes_ok))
      for (Index k = 0; k < m; ++k) {
        const VectorX c = compliance_(F.col(k));
        if (c.size() == n_dofs_) out.col(k) = c;
        else sizes_ok = false;
      }
      if (!sizes_ok) invalid("contact::ComplianceColumns", "compliance(df).size()", detail::cat("equal n_dofs = ", n_dofs_), "another size");
    }
  }
  /// C·F as a new matrix (see the overload that writes into `out`).
  [[nodiscard]] MatrixX apply_block(const Eigen::Ref<const MatrixX>& F) {
    MatrixX out(n_dofs_, F.cols());
    apply_block(F, out);
    return out;
  }

 private:
  // Room for `columns` columns; grows by doubling and never shrinks.
  void grow(Index columns) {
    const std::size_t need = static_cast<std::size_t>(columns) * static_cast<std::size_t>(n_dofs_);
    if (store_.size() < need) store_.resize(std::max(need, 2 * store_.size()));
  }
  Eigen::Map<VectorX> slot(Index s) {
    return Eigen::Map<VectorX>(store_.data() + static_cast<std::size_t>(s) * static_cast<std::size_t>(n_dofs_), n_dofs_);
  }

  Compliance compliance_;
  Index n_dofs_;
  Index calls_ = 0;
  Index count_ = 0;             // cached columns, stored side by side in store_
  std::vector<Index> slot_;     // per dof: its column in store_, or −1
  std::vector<Index> cached_;   // the dofs cached, in order
  std::vector<Index> missing_;  // prefetch's scratch
  std::vector<Scalar> store_;   // n_dofs × capacity, column-major
};

/// Which system the active-set solve factorises (the results agree to round-off).
enum class SolveForm {
  automatic,    ///< force when the candidate contacts are no more than the involved dofs, else displacement (once per solve)
  force,        ///< S_AA λ_A = −g_A: one unknown per active contact
  displacement  ///< (I + C G) y = C W D⁻¹(−g): one unknown per involved structure dof
};

/// Contact solve parameters.
template <class Scalar>
struct SolveParams {
  Scalar dt = 0;                 ///< time step Δt, s (> 0); with `particle_response`, the particles' added mass
  /// A contact force λ on particle p moves it by `particle_response · Δt² λ / m_p` over the
  /// step (> 0): 1/2 when λ is a constant acceleration over the step (the paper's added
  /// mass 2m/Δt²), 1 when it is an impulse λΔt given before the drift (added mass m/Δt²).
  Scalar particle_response = Scalar(0.5);
  int max_iterations = 50;       ///< active-set iterations before the Gauss-Seidel fallback (≥ 1)
  Scalar gap_tolerance = 1e-12;  ///< m (≥ 0): an inactive contact is violated when its gap < −tolerance
  SolveForm form = SolveForm::automatic;  ///< the system solved per active-set iteration

  /// Throws `std::invalid_argument` on Δt ≤ 0, max_iterations < 1, tolerance < 0.
  void validate() const {
    require_positive(dt, "contact::SolveParams", "dt");
    require_positive(particle_response, "contact::SolveParams", "particle_response");
    require(max_iterations >= 1, "contact::SolveParams", "max_iterations", "be >= 1", max_iterations);
    require_non_negative(gap_tolerance, "contact::SolveParams", "gap_tolerance");
  }
};

/// Result of one contact solve.
template <SpaceLike S>
struct ContactSolution {
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  std::vector<Scalar> lambda;   ///< normal force on the particle per contact, ≥ 0, N (2-D: N per m depth)
  std::vector<Scalar> gap;      ///< linearised gap after the solve per contact, m (0 where λ > 0)
  Eigen::Matrix<Scalar, S::dim, Eigen::Dynamic> acceleration;  ///< λ n / m_p per contact, m/s²
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> nodal_force;         ///< full-dof reaction on the structure, N
  Index n_active = 0;           ///< contacts with λ > 0
  int iterations = 0;           ///< active-set iterations used (plus Gauss-Seidel sweeps in the fallback)
  bool converged = false;       ///< complementarity met within the gap tolerance
  bool fallback = false;        ///< the projected Gauss-Seidel fallback ran
  Vector force_on_fluid = Vector::Zero();      ///< Σ λ n, N
  Vector force_on_structure = Vector::Zero();  ///< Σ over nodes of the nodal force, N
};

/// Working storage of `solve_contacts`, kept between calls so that a solve every
/// step reuses it (its vectors keep their capacity). One per concurrent solve.
template <class Scalar>
struct SolveScratch {
  std::vector<Index> local, involved, r_slot, miss, act;
  std::vector<Index> w_idx;
  std::vector<Scalar> w_val, dk, g, lambda, y, c, r, f, saa, gm, mm, yf;
  std::vector<char> active;

  /// Makes room now for problems of up to `involved` involved structure dofs on a
  /// structure of `n_dofs` dofs (the force form's responses are at most as many, as
  /// it is only chosen with no more contacts than involved dofs): 2·n_dofs·involved
  /// + 4·involved² values, written, so resident. Returns the bytes reserved.
  std::size_t reserve(Index n_dofs, Index involved) {
    const auto nb = static_cast<std::size_t>(n_dofs * involved), bb = static_cast<std::size_t>(involved * involved);
    for (auto* v : {&r, &f})
      if (v->size() < nb) v->resize(nb);
    for (auto* v : {&c, &saa, &gm, &mm})
      if (v->size() < bb) v->resize(bb);
    return (2 * nb + 4 * bb) * sizeof(Scalar);
  }
};

/// Solves the contact problem for `contacts` (at most one per particle, in
/// strictly ascending particle order, as `SegmentSearch::find` and `FaceSearch::find` return them; the
/// gaps are taken as given — shift them first to account for loads already on
/// the particles or the structure). `mass` holds every particle's mass (kg; 2-D:
/// kg/m), `columns` the structure's compliance, `dofs(node, k)` its numbering.
/// The solution goes to `out`, working storage to `scratch`: with both kept
/// between calls, a solve allocates no memory once they have grown to the largest
/// contact set. Throws `std::invalid_argument` on bad input, before any work.
template <SpaceLike S, class Columns, class DofMap = InterleavedDofs<S::dim>>
void solve_contacts_into(std::span<const Contact<S>> contacts,
                         const Eigen::Ref<const Eigen::Matrix<typename S::Scalar, Eigen::Dynamic, 1>>& mass, Columns& columns,
                         const SolveParams<typename S::Scalar>& params, SolveScratch<typename S::Scalar>& scratch,
                         ContactSolution<S>& out, DofMap dofs = {}) {
  using Scalar = typename S::Scalar;
  using VectorX = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using MatrixX = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using VectorMap = Eigen::Map<VectorX>;
  using MatrixMap = Eigen::Map<MatrixX>;
  SolveScratch<Scalar>& ws = scratch;
  // A view of `buf` as rows × cols, growing it (never shrinking) to fit.
  auto view = [](std::vector<Scalar>& buf, Index rows, Index cols) {
    const auto need = static_cast<std::size_t>(rows * cols);
    if (buf.size() < need) buf.resize(need);
    return MatrixMap(buf.data(), rows, cols);
  };
  auto vec = [](std::vector<Scalar>& buf, Index n) {
    if (buf.size() < static_cast<std::size_t>(n)) buf.resize(static_cast<std::size_t>(n));
    return VectorMap(buf.data(), n);
  };
  constexpr int D = S::dim;
  constexpr int K = Contact<S>::facet_nodes;
  constexpr int kEntries = K * D;
  params.validate();
  const auto nc = static_cast<Index>(contacts.size());
  const Index n_dofs = columns.size();
  for (Index k = 0; k < nc; ++k) {
    const Contact<S>& c = contacts[static_cast<std::size_t>(k)];
    if (!(c.particle >= 0 && c.particle < mass.size()))
      invalid("contact::solve_contacts", "particle index", detail::cat("lie in [0, ", mass.size(), ")"), c.particle);
    require(k == 0 || c.particle > contacts[static_cast<std::size_t>(k - 1)].particle, "contact::solve_contacts",
            "contacts", "be in strictly ascending particle order (one per particle)", c.particle);
    require_positive(mass[c.particle], "contact::solve_contacts", "particle mass");
    require(c.xi >= Scalar(0) && c.xi <= Scalar(1), "contact::solve_contacts", "xi", "lie in [0, 1]", c.xi);
    if constexpr (D == 3)
      require(c.eta >= Scalar(0) && c.eta <= Scalar(1), "contact::solve_contacts", "eta", "lie in [0, 1]", c.eta);
    require(std::isfinite(c.gap), "contact::solve_contacts", "gap", "be finite", c.gap);
    for (Index node : c.nodes())
      for (int d = 0; d < D; ++d) {
        const Index dof = dofs(node, d);
        if (!(dof >= 0 && dof < n_dofs))
          invalid("contact::solve_contacts", "node dof", detail::cat("lie in [0, ", n_dofs, ")"), dof);
      }
  }

  out.n_active = 0;
  out.iterations = 0;
  out.converged = false;
  out.fallback = false;
  out.force_on_fluid.setZero();
  out.force_on_structure.setZero();
  out.lambda.assign(static_cast<std::size_t>(nc), Scalar(0));
  out.gap.resize(static_cast<std::size_t>(nc));
  out.acceleration.setZero(D, nc);
  out.nodal_force.setZero(n_dofs);
  bool any_active = false;
  for (const Contact<S>& c : contacts) any_active = any_active || c.gap < Scalar(0);
  if (!any_active) {  // λ = 0 already satisfies complementarity: no compliance needed
    for (Index k = 0; k < nc; ++k) out.gap[static_cast<std::size_t>(k)] = contacts[static_cast<std::size_t>(k)].gap;
    out.converged = true;
    return;
  }

  // W in compressed form: per contact 2D (local dof, weight) pairs; local dofs = involved dofs.
  std::vector<Index>& local = ws.local;
  std::vector<Index>& involved = ws.involved;
  std::vector<Index>& w_idx = ws.w_idx;
  std::vector<Scalar>& w_val = ws.w_val;
  local.assign(static_cast<std::size_t>(n_dofs), -1);
  involved.clear();
  w_idx.assign(static_cast<std::size_t>(nc * kEntries), 0);
  w_val.assign(static_cast<std::size_t>(nc * kEntries), Scalar(0));
  VectorMap Dk = vec(ws.dk, nc), g = vec(ws.g, nc);
  for (Index k = 0; k < nc; ++k) {
    const Contact<S>& c = contacts[static_cast<std::size_t>(k)];
    Dk[k] = params.particle_response * params.dt * params.dt / mass[c.particle];
    g[k] = c.gap;
    const auto nodes = c.nodes();
    const auto shares = c.weights();
    for (int e = 0; e < K; ++e) {
      const Index node = nodes[static_cast<std::size_t>(e)];
      const Scalar share = shares[static_cast<std::size_t>(e)];
      for (int d = 0; d < D; ++d) {
        const auto slot = static_cast<std::size_t>(k * kEntries + e * D + d);
        const Index dof = dofs(node, d);
        const Scalar w = -share * c.normal[d];
        if (w != Scalar(0) && local[static_cast<std::size_t>(dof)] < 0) {
          local[static_cast<std::size_t>(dof)] = static_cast<Index>(involved.size());
          involved.push_back(dof);
        }
        w_idx[slot] = w != Scalar(0) ? local[static_cast<std::size_t>(dof)] : 0;
        w_val[slot] = w;
      }
    }
  }
  const auto ni = static_cast<Index>(involved.size());
  // The force form needs the structure's response C w_k to each contact's load
  // (one compliance column per contact that becomes active, at most nc); the
  // displacement form needs C_II (one per involved dof, ni).
  const bool force_form = params.form == SolveForm::force || (params.form == SolveForm::automatic && nc <= ni);
  MatrixMap C(nullptr, 0, 0);  // C_II, for the displacement form and the Gauss-Seidel fallback (built on demand)
  bool have_C = false;
  // K̂ is symmetric; remove round-off asymmetry (each pair gets ½(a + b), as ½(C + Cᵀ) gives).
  auto symmetrise = [](MatrixMap& A) {
    for (Index j = 0; j < A.cols(); ++j)
      for (Index i = 0; i <= j; ++i) A(i, j) = A(j, i) = Scalar(0.5) * (A(i, j) + A(j, i));
  };
  auto build_C = [&] {
    if (have_C && ni > 0) return;
    have_C = true;
    new (&C) MatrixMap(view(ws.c, ni, ni).data(), ni, ni);  // re-seat the map (Eigen's documented idiom)
    columns.prefetch(involved);
    for (Index j = 0; j < ni; ++j) {
      const auto col = columns.column(involved[static_cast<std::size_t>(j)]);
      for (Index i = 0; i < ni; ++i) C(i, j) = col[involved[static_cast<std::size_t>(i)]];
    }
    symmetrise(C);
  };
  if (!force_form) build_C();

  auto w_dot = [&](Index k, const VectorX& y) {
    Scalar s = 0;
    for (int e = 0; e < kEntries; ++e) {
      const auto slot = static_cast<std::size_t>(k * kEntries + e);
      s += w_val[slot] * y[w_idx[slot]];
    }
    return s;
  };
  VectorMap lambda = vec(ws.lambda, nc), y = vec(ws.y, ni);
  lambda.setZero();
  y.setZero();
  std::vector<char>& active = ws.active;
  active.assign(static_cast<std::size_t>(nc), 0);
  for (Index k = 0; k < nc; ++k) active[static_cast<std::size_t>(k)] = g[k] < Scalar(0);

  // Force form: R.col(r_slot[k]) = C w_k (full dofs), computed in blocks as contacts become active.
  // One column per contact that became active, side by side in ws.r (grown as needed).
  Index r_used = 0;
  std::vector<Index>& r_slot = ws.r_slot;
  r_slot.assign(static_cast<std::size_t>(nc), -1);
  auto ensure_responses = [&](const std::vector<Index>& ks) {
    std::vector<Index>& miss = ws.miss;
    miss.clear();
    for (Index k : ks)
      if (r_slot[static_cast<std::size_t>(k)] < 0) miss.push_back(k);
    if (miss.empty()) return;
    const auto m = static_cast<Index>(miss.size());
    MatrixMap F = view(ws.f, n_dofs, m);
    F.setZero();
    for (Index j = 0; j < m; ++j)
      for (int e = 0; e < kEntries; ++e) {
        const auto se = static_cast<std::size_t>(miss[static_cast<std::size_t>(j)] * kEntries + e);
        if (w_val[se] != Scalar(0)) F(involved[static_cast<std::size_t>(w_idx[se])], j) += w_val[se];
      }
    const Index used = r_used;
    const auto need = static_cast<std::size_t>((used + m) * n_dofs);
    if (ws.r.size() < need) ws.r.resize(need);  // keeps the columns already computed
    columns.apply_block(F, MatrixMap(ws.r.data() + static_cast<std::size_t>(used * n_dofs), n_dofs, m));
    r_used += m;
    for (Index j = 0; j < m; ++j) r_slot[static_cast<std::size_t>(miss[static_cast<std::size_t>(j)])] = used + j;
  };
  const auto R = [&](Index slot) {
    return Eigen::Map<const VectorX>(ws.r.data() + static_cast<std::size_t>(slot * n_dofs), n_dofs);
  };

  // Solve the equality-constrained problem on the active set A; y = C W λ (at the
  // involved dofs). Force form: S_AA λ_A = −g_A, S_AA = D_A + W_Aᵀ C W_A (n_A
  // unknowns, a dense LDLᵀ), the cheaper one when the contacts are fewer than the
  // involved dofs, as along a plate's face. Displacement form: (I + C G) y =
  // C W D⁻¹(−g) (n_I unknowns, a dense LU after the product C G), when many
  // contacts share few dofs.
  std::vector<Index>& act = ws.act;
  VectorMap yf = vec(ws.yf, n_dofs);
  auto solve_active = [&]() {
    act.clear();
    for (Index k = 0; k < nc; ++k)
      if (active[static_cast<std::size_t>(k)]) act.push_back(k);
    const auto na = static_cast<Index>(act.size());
    if (na == 0) {
      y.setZero();
      lambda.setZero();
      return;
    }
    if (force_form) {
      ensure_responses(act);
      MatrixMap Saa = view(ws.saa, na, na);
      for (Index b = 0; b < na; ++b) {
        const auto rb = R(r_slot[static_cast<std::size_t>(act[static_cast<std::size_t>(b)])]);
        for (Index a = 0; a < na; ++a) {
          const Index k = act[static_cast<std::size_t>(a)];
          Scalar s = 0;
          for (int e = 0; e < kEntries; ++e) {
            const auto se = static_cast<std::size_t>(k * kEntries + e);
            if (w_val[se] != Scalar(0)) s += w_val[se] * rb[involved[static_cast<std::size_t>(w_idx[se])]];
          }
          Saa(a, b) = s;
        }
      }
      symmetrise(Saa);
      VectorX la(na);
      for (Index a = 0; a < na; ++a) {
        const Index k = act[static_cast<std::size_t>(a)];
        Saa(a, a) += Dk[k];
        la[a] = -g[k];
      }
      {
        Eigen::LDLT<Eigen::Ref<MatrixX>> ldlt(Saa);  // in place: the factor overwrites Saa
        la = ldlt.solve(la);
      }
      yf.setZero();
      for (Index a = 0; a < na; ++a) yf += la[a] * R(r_slot[static_cast<std::size_t>(act[static_cast<std::size_t>(a)])]);
      for (Index i = 0; i < ni; ++i) y[i] = yf[involved[static_cast<std::size_t>(i)]];
      lambda.setZero();
      for (Index a = 0; a < na; ++a) lambda[act[static_cast<std::size_t>(a)]] = la[a];
      return;
    }
    MatrixMap G = view(ws.gm, ni, ni);
    G.setZero();
    VectorX b = VectorX::Zero(ni);
    for (Index k : act) {
      const Scalar inv = Scalar(1) / Dk[k];
      for (int e = 0; e < kEntries; ++e) {
        const auto se = static_cast<std::size_t>(k * kEntries + e);
        b[w_idx[se]] += w_val[se] * inv * (-g[k]);
        for (int f = 0; f < kEntries; ++f) {
          const auto sf = static_cast<std::size_t>(k * kEntries + f);
          G(w_idx[se], w_idx[sf]) += w_val[se] * w_val[sf] * inv;
        }
      }
    }
    MatrixMap M = view(ws.mm, ni, ni);
    M.noalias() = C * G;
    M.diagonal().array() += Scalar(1);
    {
      Eigen::PartialPivLU<Eigen::Ref<MatrixX>> lu(M);  // in place: the factor overwrites M
      y = lu.solve(C * b);
    }
    for (Index k = 0; k < nc; ++k)
      lambda[k] = active[static_cast<std::size_t>(k)] ? (-g[k] - w_dot(k, y)) / Dk[k] : Scalar(0);
  };

  bool done = false;
  for (int it = 0; it < params.max_iterations && !done; ++it) {
    ++out.iterations;
    solve_active();
    bool dropped = false;
    for (Index k = 0; k < nc; ++k)
      if (active[static_cast<std::size_t>(k)] && lambda[k] < Scalar(0)) {
        active[static_cast<std::size_t>(k)] = 0;
        dropped = true;
      }
    if (dropped) continue;
    bool added = false;
    for (Index k = 0; k < nc; ++k)
      if (!active[static_cast<std::size_t>(k)] && g[k] + w_dot(k, y) < -params.gap_tolerance) {
        active[static_cast<std::size_t>(k)] = 1;
        added = true;
      }
    done = !added;
  }

  if (!done) {
    // Projected Gauss-Seidel on S = D + WᵀCW from a feasible start; converges for SPD S.
    out.fallback = true;
    build_C();
    lambda = lambda.cwiseMax(Scalar(0));
    y.setZero();
    for (Index k = 0; k < nc; ++k)
      for (int e = 0; e < kEntries; ++e) {
        const auto se = static_cast<std::size_t>(k * kEntries + e);
        y += (lambda[k] * w_val[se]) * C.col(w_idx[se]);
      }
    VectorX Skk(nc);
    for (Index k = 0; k < nc; ++k) {
      Scalar s = Dk[k];
      for (int e = 0; e < kEntries; ++e)
        for (int f = 0; f < kEntries; ++f) {
          const auto se = static_cast<std::size_t>(k * kEntries + e), sf = static_cast<std::size_t>(k * kEntries + f);
          s += w_val[se] * C(w_idx[se], w_idx[sf]) * w_val[sf];
        }
      Skk[k] = s;
    }
    for (int sweep = 0; sweep < 1000; ++sweep) {
      ++out.iterations;
      Scalar change = 0;
      for (Index k = 0; k < nc; ++k) {
        const Scalar r = g[k] + Dk[k] * lambda[k] + w_dot(k, y);
        const Scalar next = std::max(Scalar(0), lambda[k] - r / Skk[k]);
        const Scalar dl = next - lambda[k];
        if (dl == Scalar(0)) continue;
        for (int e = 0; e < kEntries; ++e) {
          const auto se = static_cast<std::size_t>(k * kEntries + e);
          y += (dl * w_val[se]) * C.col(w_idx[se]);
        }
        lambda[k] = next;
        change = std::max(change, std::abs(dl) * Skk[k]);
      }
      if (change <= params.gap_tolerance) break;
    }
  }

  bool ok = true;
  for (Index k = 0; k < nc; ++k) {
    const Contact<S>& c = contacts[static_cast<std::size_t>(k)];
    const Scalar l = lambda[k];
    const Scalar gk = g[k] + Dk[k] * l + w_dot(k, y);
    out.lambda[static_cast<std::size_t>(k)] = l;
    out.gap[static_cast<std::size_t>(k)] = gk;
    if (gk < -params.gap_tolerance * Scalar(1 + nc) || l < Scalar(0)) ok = false;
    if (l > Scalar(0)) ++out.n_active;
    out.acceleration.col(k) = (l / mass[c.particle]) * c.normal;
    out.force_on_fluid += l * c.normal;
    const auto nodes = c.nodes();
    const auto shares = c.weights();
    for (int e = 0; e < K; ++e) {
      const Index node = nodes[static_cast<std::size_t>(e)];
      const Scalar share = shares[static_cast<std::size_t>(e)];
      for (int d = 0; d < D; ++d) {
        const Scalar f = -share * l * c.normal[d];
        out.nodal_force[dofs(node, d)] += f;
        out.force_on_structure[d] += f;
      }
    }
  }
  out.converged = ok;
}

/// `solve_contacts_into` with storage of its own: the solution, returned.
template <SpaceLike S, class Columns, class DofMap = InterleavedDofs<S::dim>>
[[nodiscard]] ContactSolution<S> solve_contacts(
    std::span<const Contact<S>> contacts, const Eigen::Ref<const Eigen::Matrix<typename S::Scalar, Eigen::Dynamic, 1>>& mass,
    Columns& columns, const SolveParams<typename S::Scalar>& params, DofMap dofs = {}) {
  SolveScratch<typename S::Scalar> scratch;
  ContactSolution<S> out;
  solve_contacts_into<S>(contacts, mass, columns, params, scratch, out, dofs);
  return out;
}

}  // namespace sphfem::contact
