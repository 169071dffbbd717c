#pragma once
/// \file
/// The SPH fluid on MPI ranks (optional: needs MPI, target `sphfem::mpi`). Space is
/// cut into one region per rank: slabs along one axis, or boxes by recursive bisection
/// on the cell grid. Each rank owns the particles in its region and runs a
/// `sph::Fluid` over them and their halo, the particles of other ranks within
/// `2 κh + margin` of the region (`3 κh + margin` with fixed wall particles or solids).
/// Once per step the owners send every neighbour rank the current state of the
/// particles it needs (halo copies) and the particles that have crossed into its region
/// (migration), in one neighbour exchange. Two support radii, not one, because a halo
/// particle's density is advanced on the rank that holds its copy, from its own
/// neighbour sum, before the owned particles' forces read it; a wall particle's
/// velocity, extrapolated from the fluid around it, enters that sum, which adds the
/// third. The margin covers the motion of both within the step. OpenMP works inside each rank as
/// in a single process. The regions are recut by measured work (or by particle count)
/// when the imbalance exceeds a set fraction.
///
/// On one rank the run is the single-process run, bit for bit. On several, every
/// particle's sums have the same terms as in one process but not the same order: the
/// pair loops visit each pair once and split the sums by fixed chunks of the rank's
/// own particles, and those chunks differ from the whole set's. The results agree to
/// round-off per step (tests/mpi/distributed_fluid.mpi.cpp: 1e-12 relative per step,
/// measured 10⁻¹⁵–10⁻¹⁴), and a long run's chaotic free surface lets that round-off
/// grow as in any other change of summation order (docs/distributed.md).

// The C API only: the deprecated C++ bindings do not compile warning-free.
#ifndef OMPI_SKIP_MPICXX
#define OMPI_SKIP_MPICXX 1
#endif
#ifndef MPICH_SKIP_MPICXX
#define MPICH_SKIP_MPICXX 1
#endif
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <tuple>
#include <utility>
#include <vector>

#include <sphfem/core/box.hpp>
#include <sphfem/core/error.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/sph/fluid.hpp>
#include <sphfem/sph/particles.hpp>
#include <sphfem/sph/stability.hpp>

namespace sphfem::mpi {

/// How space is cut into the ranks' regions.
enum class Cuts {
  slabs,     ///< one slab per rank along one axis (the default): at most two neighbours a rank
  bisection  ///< recursive bisection on the cell grid: each cut halves a part's rank range, across
             ///< the longest non-periodic extent of its particles, at its weighted quantile; boxes,
             ///< with less surface (halo) than slabs once a slab is thinner than the water is tall,
             ///< and up to 3^dim − 1 neighbours
};

/// The name of a kind of cut: "slabs" or "bisection" (what `sphfem-run --cuts` takes).
[[nodiscard]] constexpr const char* name(Cuts c) { return c == Cuts::slabs ? "slabs" : "bisection"; }

/// How the regions are balanced.
enum class Balance {
  work,  ///< by the measured compute time of each rank's steps (the default)
  count  ///< by particle count: deterministic, for tests and reproducible runs
};

/// How the ranks share the fluid.
struct Decomposition {
  /// How space is cut.
  Cuts cuts = Cuts::slabs;
  /// The slab axis (0 … dim−1, not periodic); −1: the tank's longest non-periodic axis.
  /// Slabs only: bisection chooses an axis per cut (leave −1).
  int axis = -1;
  /// Halo width beyond what the sums reach (two support radii, three with fixed wall
  /// particles or solids), in support radii (>= 0.25). It must cover
  /// the motion of an owned and a halo particle within one step, 2 (Δt |v + δv| +
  /// Δt²/2 |a|) at most; each step checks that and stops with an error otherwise.
  double margin = 0.5;
  /// Rebalance when the largest rank's work exceeds the mean by this fraction (> 0;
  /// infinity: never).
  double rebalance_above = 0.1;
  /// Check the imbalance every this many steps (>= 1).
  int rebalance_every = 50;
  /// What "work" is.
  Balance balance = Balance::work;

  /// Throws `std::invalid_argument` naming the field for a bad value.
  void validate(int dim) const {
    const char* where = "mpi::Decomposition";
    require(cuts == Cuts::slabs || cuts == Cuts::bisection, where, "cuts", "be slabs or bisection", static_cast<int>(cuts));
    require(axis >= -1 && axis < dim, where, "axis", sphfem::detail::cat("lie in [-1, ", dim - 1, "]"), axis);
    require(cuts == Cuts::slabs || axis == -1, where, "axis",
            "be -1 with Cuts::bisection (each cut takes the longest extent of its part)", axis);
    require(std::isfinite(margin) && margin >= 0.25, where, "margin", "be finite and >= 0.25 support radii", margin);
    require(rebalance_above > 0, where, "rebalance_above", "be > 0 (infinity: never)", rebalance_above);
    require(rebalance_every >= 1, where, "rebalance_every", "be >= 1", rebalance_every);
    require(balance == Balance::work || balance == Balance::count, where, "balance", "be work or count",
            static_cast<int>(balance));
  }
};

/// What the exchanges cost, this rank's share.
struct ExchangeStats {
  Index owned = 0;                ///< particles this rank owns now
  Index halo = 0;                 ///< halo copies it holds now
  long long migrated = 0;         ///< particles received as owner, since construction
  long long bytes_sent = 0;       ///< bytes sent by the exchanges and rebalances, since construction
  long long exchanges = 0;        ///< per-step exchanges done
  double exchange_s = 0;          ///< wall time in the per-step exchanges (packing, MPI, unpacking), s
  double exchange_mpi_s = 0;      ///< the part of it inside the MPI calls (transfer, and waiting for slower ranks), s
  double compute_s = 0;           ///< wall time in the fluid's steps, s
  int rebalances = 0;             ///< rebalances (recuts of the regions) done
  double last_imbalance = 0;      ///< max/mean − 1 of the ranks' work at the last check

  /// Writes or reads (`Ar::loading`, sphfem/io/checkpoint.hpp) every figure.
  template <class Ar>
  void serialize(Ar& ar) {
    ar(owned, halo, migrated, bytes_sent, exchanges, exchange_s, exchange_mpi_s, compute_s, rebalances, last_imbalance);
  }
};

namespace detail {
template <class T>
MPI_Datatype datatype() {
  if constexpr (std::is_same_v<T, double>) return MPI_DOUBLE;
  else if constexpr (std::is_same_v<T, float>) return MPI_FLOAT;
  else if constexpr (std::is_same_v<T, long long>) return MPI_LONG_LONG;
  else if constexpr (std::is_same_v<T, long>) return MPI_LONG;
  else if constexpr (std::is_same_v<T, int>) return MPI_INT;
  else static_assert(sizeof(T) == 0, "sphfem::mpi: no MPI datatype for this type");
}

/// Throws `std::runtime_error` naming the MPI call when it did not succeed.
inline void check(int rc, const char* call) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, text, &len);
  throw std::runtime_error(sphfem::detail::cat("sphfem::mpi: ", call, " failed: ", std::string(text, static_cast<std::size_t>(len))));
}
}  // namespace detail

/// Stops every rank of `comm` with the first failing rank's message when any rank
/// failed: `failure` is this rank's (empty: none). Collective; throws
/// `std::runtime_error` with that message and, on more than one rank, the failing
/// rank (`... [rank 1 of 4]`) on every rank.
inline void agree_or_throw(MPI_Comm comm, const std::string& failure) {
  int rank = 0, ranks = 1;
  detail::check(MPI_Comm_rank(comm, &rank), "MPI_Comm_rank");
  detail::check(MPI_Comm_size(comm, &ranks), "MPI_Comm_size");
  if (ranks == 1) {
    if (!failure.empty()) throw std::runtime_error(failure);
    return;
  }
  int first_bad = failure.empty() ? ranks : rank;
  detail::check(MPI_Allreduce(MPI_IN_PLACE, &first_bad, 1, MPI_INT, MPI_MIN, comm), "MPI_Allreduce");
  if (first_bad == ranks) return;
  std::string text = failure;
  int len = static_cast<int>(text.size());
  detail::check(MPI_Bcast(&len, 1, MPI_INT, first_bad, comm), "MPI_Bcast");
  text.resize(static_cast<std::size_t>(len));
  detail::check(MPI_Bcast(text.data(), len, MPI_CHAR, first_bad, comm), "MPI_Bcast");
  throw std::runtime_error(sphfem::detail::cat(text, " [rank ", first_bad, " of ", ranks, "]"));
}

/// A `sph::Fluid` type `FluidT` run on the ranks of an MPI communicator (see the file
/// comment). Every member is collective unless it says otherwise. The integrator must
/// keep nothing per particle between steps (`I::stateless`: leap-frog).
template <class FluidT>
class DistributedFluid {
 public:
  using Space = typename FluidT::Space;
  using Scalar = typename Space::Scalar;
  using Vector = typename Space::Vector;
  using Models = typename FluidT::Models;
  static constexpr int dim = Space::dim;
  static_assert(FluidT::IntegratorType::stateless,
                "sphfem::mpi::DistributedFluid: the fluid's integrator keeps per-particle state between steps "
                "(Verlet); use sph::LeapFrog");

  /// Collective over `comm`. `mine` is this rank's share of the initial particles, in
  /// any split (all on rank 0 and none elsewhere will do; the ids must be unique
  /// across ranks and are kept). Cuts the regions by particle count, sends each particle
  /// to its owner, builds each rank's fluid over its particles and their halo (the
  /// `Fluid` constructor's checks apply) and hands out the halos' rates. Throws
  /// `std::invalid_argument` for a bad decomposition, a periodic slab axis, a tank
  /// periodic on every axis or a rank left without particles. Regions narrower than
  /// the halo are allowed: a rank then exchanges with every rank within reach, not only
  /// the adjacent ones.
  DistributedFluid(MPI_Comm comm, sph::Particles<Space> mine, const sph::FluidParams<Space>& params,
                   const Models& models, const Decomposition& decomposition = {})
      : comm_(comm), params_(params), decomposition_(decomposition) {
    int up = 0;
    detail::check(MPI_Initialized(&up), "MPI_Initialized");
    require(up != 0, "mpi::DistributedFluid", "MPI", "be initialised (MPI_Init) before the fluid is built", "not initialised");
    decomposition_.validate(dim);
    detail::check(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
    detail::check(MPI_Comm_size(comm_, &ranks_), "MPI_Comm_size");
    const Scalar r = sph::support_radius(models.kernel, params.h);
    axis_ = decomposition_.axis >= 0 ? decomposition_.axis : longest_open_axis(params.tank);
    require(!params.tank.periodic[static_cast<std::size_t>(axis_)], "mpi::DistributedFluid", "decomposition.axis",
            "not be a periodic axis of the tank", axis_);
    bisect_ = decomposition_.cuts == Cuts::bisection;
    // A halo copy's density update reads its neighbours, so an owned particle's force
    // reads state two supports out; a fixed wall particle's velocity is extrapolated
    // from the fluid one support around it, which adds a third.
    const bool wall_particles = params.wall_model == sph::WallModel::fixed_particles || !params.solids.empty();
    halo_width_ = static_cast<double>(r) * ((wall_particles ? 3 : 2) + decomposition_.margin);
    margin_ = static_cast<double>(r) * decomposition_.margin;
    bin_ = static_cast<double>(r);
    if (ranks_ == 1) {
      // One rank: the single-process fluid itself, nothing exchanged.
      if (!bisect_) bounds_ = {-inf(), inf()};
      region_lo_.assign(dim, -inf());
      region_hi_.assign(dim, inf());
      fluid_.emplace(std::move(mine), params, models.eos, models.viscosity, models.xsph, models.diffusion,
                     models.kernel, models.integrator);
      owned_ = fluid_->particles().size();
      stats_.owned = owned_;
      return;
    }
    // Regions by count, then every particle to its owner.
    std::vector<double> weight(static_cast<std::size_t>(mine.size()), 1.0);
    cut(mine, weight);
    redistribute(mine);
    Index owned_count = mine.size();
    Index total = owned_count;
    detail::check(MPI_Allreduce(MPI_IN_PLACE, &total, 1, detail::datatype<long long>(), MPI_SUM, comm_), "MPI_Allreduce");
    Index fewest = owned_count;
    detail::check(MPI_Allreduce(MPI_IN_PLACE, &fewest, 1, detail::datatype<long long>(), MPI_MIN, comm_), "MPI_Allreduce");
    require(fewest > 0, "mpi::DistributedFluid", "ranks", "leave every rank some particles",
            sphfem::detail::cat(ranks_, " ranks for ", total, " particles"));
    // The fluid over the owned particles and their halo (zero rates yet); its
    // constructor reorders them and evaluates the owned particles' rates, which are
    // complete because the halo is. Then the owners hand out the halos' rates.
    std::vector<Index> owned_ids(mine.id().data(), mine.id().data() + mine.size());
    std::sort(owned_ids.begin(), owned_ids.end());
    sph::FluidParams<Space> local = params;
    local.reorder_every = std::numeric_limits<int>::max();  // the owned-first order is ours to keep
    std::vector<Scalar> no_xsph;
    sph::Particles<Space> with_halo = exchange_from(mine, owned_count, no_xsph);
    fluid_.emplace(std::move(with_halo), local, models.eos, models.viscosity, models.xsph, models.diffusion,
                   models.kernel, models.integrator);
    const auto ids = fluid_->particles().id();
    std::vector<Index> order;
    for (Index i = 0; i < fluid_->particles().size(); ++i)
      if (std::binary_search(owned_ids.begin(), owned_ids.end(), ids[i])) order.push_back(i);
    owned_ = static_cast<Index>(order.size());
    const sph::Particles<Space> owned = subset(fluid_->particles(), order);
    exchange_and_replace(owned, owned_, xsph_of(order));
  }

  DistributedFluid(const DistributedFluid&) = delete;
  DistributedFluid& operator=(const DistributedFluid&) = delete;
  /// Frees the neighbour communicator (unless MPI is finalised already).
  ~DistributedFluid() {
    int done = 0;
    MPI_Finalized(&done);
    if (!done && graph_ != MPI_COMM_NULL) MPI_Comm_free(&graph_);
  }

  /// Advances every rank by `dt` (> 0, s, the same on every rank): the fluid's step
  /// with `hook(local_fluid, dt)`, then the exchange that brings the halo copies to
  /// the new state. The owned particles are the first `owned()` of
  /// `local().particles()`. A halo copy carries the `a_ext` its owner had at the last
  /// exchange, so an `a_ext` that the hook (or the caller, between steps) writes acts
  /// on the owned particles in this step and on their copies from the next one: for
  /// the same answer on any rank count, set it as a function of the state on every
  /// local particle. Throws on every rank when the step fails on any (the failing
  /// rank's message, `std::runtime_error`), and `std::runtime_error` naming step and
  /// time when the step would move particles further than the halo margin covers.
  template <class Hook = sph::NoHook>
  void step(Scalar dt, Hook&& hook = {}) {
    require(std::isfinite(static_cast<double>(dt)) && dt > Scalar(0), "mpi::DistributedFluid::step", "dt",
            "be finite and > 0", dt);
    if (ranks_ > 1) {
      if (graph_stale_) {
        build_graph();
        graph_stale_ = false;
      }
      // A recut hands particles to other ranks before the step, not after the last
      // one, so that this step's evaluation derives what a rank keeps of its local set
      // (the wall particles' extrapolated state, which `solid_loads` reads after the
      // step) from the set of the new regions.
      if (since_check_ >= decomposition_.rebalance_every) check_balance();
      check_motion(dt);
      if (since_sort_ >= params_.reorder_every) sort_owned_ = true;
    }
    std::string failure;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      fluid_->step(dt, std::forward<Hook>(hook));
    } catch (const std::exception& e) {
      failure = e.what();
    }
    const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats_.compute_s += spent;
    window_s_ += spent;
    agree_or_throw(failure);
    if (ranks_ == 1) return;
    ++since_check_;
    ++since_sort_;
    exchange_and_replace(fluid_->particles(), owned_, xsph_of(owned_));
  }

  /// The global stable step, s: the least of the ranks' `Fluid::stable_dt()` (each
  /// over its owned particles and their halo copies, all current), which is the
  /// single-process formula on the global maxima.
  [[nodiscard]] Scalar stable_dt() const {
    Scalar dt = fluid_->stable_dt();
    if (ranks_ > 1)
      detail::check(MPI_Allreduce(MPI_IN_PLACE, &dt, 1, detail::datatype<Scalar>(), MPI_MIN, comm_), "MPI_Allreduce");
    return dt;
  }

  /// Advances by `stable_dt()` (capped by `max_dt`); returns the step used.
  template <class Hook = sph::NoHook>
  Scalar step_adaptive(Hook&& hook = {}, Scalar max_dt = std::numeric_limits<Scalar>::infinity()) {
    const Scalar dt = std::min(stable_dt(), max_dt);
    step(dt, std::forward<Hook>(hook));
    return dt;
  }

  /// This rank's fluid (local, not collective): its first `owned()` particles are
  /// the rank's own, the rest halo copies whose fields hold their owners' values of
  /// the start of the current step.
  [[nodiscard]] const FluidT& local() const { return *fluid_; }
  /// The same, to edit between steps (local). An edit of an owned particle reaches its
  /// halo copies at the next exchange; for the same answer on any rank count make the
  /// same edit on the copies (they have the owner's fields, so the same rule gives the
  /// same bits).
  [[nodiscard]] FluidT& local() { return *fluid_; }
  /// Particles this rank owns (local).
  [[nodiscard]] Index owned() const { return owned_; }
  /// A copy of the particles this rank owns, every field (local).
  [[nodiscard]] sph::Particles<Space> owned_particles() const { return subset(fluid_->particles(), first(owned_)); }
  /// The communicator (local).
  [[nodiscard]] MPI_Comm communicator() const { return comm_; }
  /// Simulated time, s (local; the same on every rank).
  [[nodiscard]] double time() const { return fluid_->time(); }
  /// Steps taken (local).
  [[nodiscard]] long long step_count() const { return fluid_->step_count(); }
  /// This rank and the rank count (local).
  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int ranks() const { return ranks_; }
  /// How space is cut (local).
  [[nodiscard]] Cuts cuts() const { return decomposition_.cuts; }
  /// The slab axis; −1 with bisection (local).
  [[nodiscard]] int axis() const { return bisect_ ? -1 : axis_; }
  /// The slab bounds along the axis, ranks + 1 values from −∞ to +∞, m; empty with
  /// bisection (local).
  [[nodiscard]] const std::vector<double>& bounds() const { return bounds_; }
  /// Rank q's region (0 <= q < ranks()), m, with ±∞ where it is open: the points x with
  /// lo <= x < hi on every axis (local). Throws `std::invalid_argument` for q out of range.
  [[nodiscard]] Box<Space> region(int q) const {
    require(q >= 0 && q < ranks_, "mpi::DistributedFluid::region", "q", sphfem::detail::cat("lie in [0, ", ranks_ - 1, "]"), q);
    Box<Space> b;
    for (int c = 0; c < dim; ++c) {
      b.lo[c] = static_cast<Scalar>(region_lo_[static_cast<std::size_t>(q * dim + c)]);
      b.hi[c] = static_cast<Scalar>(region_hi_[static_cast<std::size_t>(q * dim + c)]);
    }
    return b;
  }
  /// The ranks this rank exchanges with at every step (regions within two halo widths
  /// of its own), local.
  [[nodiscard]] const std::vector<int>& neighbours() const { return neighbours_; }
  /// Halo width, m (local).
  [[nodiscard]] double halo_width() const { return halo_width_; }
  /// The exchanges' cost on this rank (local).
  [[nodiscard]] const ExchangeStats& stats() const { return stats_; }

  /// Writes or reads (`Ar::loading`, sphfem/io/checkpoint.hpp) this rank's share of
  /// the run (local): the rank and rank count, the cuts (their kind, the slab bounds or
  /// the bisection tree, the regions), the owned count, the
  /// phases of the cell sort and the balance check, the exchange figures and the
  /// rank's fluid (its particles and their halo as of the last exchange). Read into a
  /// fluid built from the same scene on the same rank count (another count or another
  /// rank's state is refused through `ar.fail`); the neighbour graph is rebuilt at the
  /// next step, where every rank takes part. With `Balance::count` a resumed run equals the uninterrupted one
  /// bit for bit; with `Balance::work` the rebalancing follows measured times and so
  /// differs from run to run anyway.
  template <class Ar>
  void serialize(Ar& ar) {
    int ranks = ranks_, rank = rank_;
    ar(ranks, rank);
    if constexpr (Ar::loading)
      if (ranks != ranks_ || rank != rank_)
        ar.fail(sphfem::detail::cat("it holds rank ", rank, " of ", ranks, ", read by rank ", rank_, " of ", ranks_,
                                    " (resume on the rank count that wrote it, each rank its own file)"));
    int kind = static_cast<int>(decomposition_.cuts);
    ar(kind);
    if constexpr (Ar::loading)
      if (kind != static_cast<int>(decomposition_.cuts))
        ar.fail(sphfem::detail::cat("it was cut by ", name(static_cast<Cuts>(kind)), ", read into a fluid cut by ",
                                    name(decomposition_.cuts)));
    ar(bounds_, node_axis_, node_cut_, node_child_, region_lo_, region_hi_);
    ar(owned_, since_check_, since_sort_, sort_owned_, window_s_, gravity_work_, stats_, *fluid_);
    if constexpr (Ar::loading) graph_stale_ = ranks_ > 1;
  }

  /// Stops every rank with the first failing rank's message when any rank failed:
  /// `failure` is this rank's (empty: none). Collective; throws `std::runtime_error`
  /// with that message and the failing rank on every rank.
  void agree_or_throw(const std::string& failure) const {
    if (ranks_ == 1) {
      if (!failure.empty()) throw std::runtime_error(failure);
      return;
    }
    mpi::agree_or_throw(comm_, failure);
  }

  /// Sum over the ranks of `value` (collective).
  template <class T>
  [[nodiscard]] T sum(T value) const {
    if (ranks_ > 1) detail::check(MPI_Allreduce(MPI_IN_PLACE, &value, 1, detail::datatype<T>(), MPI_SUM, comm_), "MPI_Allreduce");
    return value;
  }
  /// Largest over the ranks of `value` (collective).
  template <class T>
  [[nodiscard]] T max(T value) const {
    if (ranks_ > 1) detail::check(MPI_Allreduce(MPI_IN_PLACE, &value, 1, detail::datatype<T>(), MPI_MAX, comm_), "MPI_Allreduce");
    return value;
  }
  /// Total particle count.
  [[nodiscard]] long long count() const { return sum(static_cast<long long>(owned_)); }
  /// Total fluid mass, kg (2-D: kg per m): each rank's sum, then the sum over ranks.
  [[nodiscard]] double total_mass() const {
    double m = 0;
    const auto mass = fluid_->particles().m();
    for (Index i = 0; i < owned_; ++i) m += static_cast<double>(mass[i]);
    return sum(m);
  }
  /// Kinetic energy Σ ½ m |v|², J (2-D: J per m).
  [[nodiscard]] double kinetic_energy() const {
    double e = 0;
    const auto& p = fluid_->particles();
    for (Index i = 0; i < owned_; ++i) e += 0.5 * static_cast<double>(p.m()[i]) * static_cast<double>(p.v().col(i).squaredNorm());
    return sum(e);
  }

  /// Every rank's owned particles on rank `root`, sorted by id (empty elsewhere); for
  /// output and comparison. Collective; O(N) memory on the root.
  [[nodiscard]] sph::Particles<Space> gather(int root = 0) const {
    std::vector<char> bytes = pack_all(fluid_->particles(), owned_, nullptr, nullptr);
    return unpack_sorted(gather_bytes(bytes, root), root, nullptr);
  }

  /// Every rank's owned particles inside `box` (the closed box, m), sorted by id, on
  /// rank `root`, or on every rank when `root` < 0 (empty elsewhere); with their XSPH
  /// corrections in `xsph` (dim per particle, in the same order; none without XSPH)
  /// where it is given. For what reads the particles near a place: pressure sensors
  /// and probes, and the contact with a structure (distributed_coupled.hpp). The order
  /// by id makes what is read there the same on any rank count. Collective.
  [[nodiscard]] sph::Particles<Space> gather_in(const Box<Space>& box, int root = 0,
                                                std::vector<Scalar>* xsph = nullptr) const {
    return gather_in(std::span<const Box<Space>>(&box, 1), root, xsph);
  }
  /// The same for the particles inside any of `boxes` (each particle once; no box:
  /// none), in one collective: what several probes read.
  [[nodiscard]] sph::Particles<Space> gather_in(std::span<const Box<Space>> boxes, int root = 0,
                                                std::vector<Scalar>* xsph = nullptr) const {
    std::vector<Scalar> scratch;
    std::vector<char> bytes = pack_all(fluid_->particles(), owned_, &boxes, with_xsph ? &scratch : nullptr);
    return unpack_sorted(gather_bytes(bytes, root), root, xsph);
  }
  /// Gravity, m/s² (the body acceleration in use: `set_gravity`).
  [[nodiscard]] Vector gravity() const { return fluid_->gravity(); }
  /// `Fluid::set_gravity` on every rank (collective; `g` finite and the same on every
  /// rank): a moving tank's frame. The work of the change is summed over every rank's
  /// owned particles into `gravity_work()`. Throws `std::invalid_argument` on a
  /// non-finite g.
  void set_gravity(const Vector& g) {
    require(g.allFinite(), "mpi::DistributedFluid::set_gravity", "g", "be finite", g.transpose());
    // On several ranks the fluid counts its owned particles (`replace_particles`).
    const double w = fluid_->set_gravity(g);
    if (ranks_ > 1) gravity_work_ += sum(w);
  }
  /// The work of the gravity changes since construction (`Fluid::gravity_work`), J
  /// (2-D: J per m), over every rank's particles (local: every rank holds it).
  [[nodiscard]] double gravity_work() const { return ranks_ == 1 ? fluid_->gravity_work() : gravity_work_; }
  /// The pressure load on each solid (`Fluid::solid_loads`), summed over the ranks:
  /// each rank's pairs of its owned particles with the solids' particles. Collective.
  [[nodiscard]] std::vector<sph::SolidLoad<Space>> solid_loads() const {
    std::vector<sph::SolidLoad<Space>> loads = fluid_->solid_loads();
    if (ranks_ == 1 || loads.empty()) return loads;
    std::vector<double> flat;
    for (const auto& l : loads) {
      for (int d = 0; d < dim; ++d) flat.push_back(static_cast<double>(l.force[d]));
      flat.push_back(static_cast<double>(l.moment));
    }
    detail::check(MPI_Allreduce(MPI_IN_PLACE, flat.data(), static_cast<int>(flat.size()), MPI_DOUBLE, MPI_SUM, comm_),
                  "MPI_Allreduce");
    std::size_t at = 0;
    for (auto& l : loads) {
      for (int d = 0; d < dim; ++d) l.force[d] = static_cast<Scalar>(flat[at++]);
      l.moment = static_cast<Scalar>(flat[at++]);
    }
    return loads;
  }
  /// Particles put back out of a solid since construction (`Fluid::solid_crossings`),
  /// each counted by its owner, summed over the ranks. Collective.
  [[nodiscard]] long long solid_crossings() const { return sum(fluid_->solid_crossings()); }

 private:
  static constexpr bool with_xsph = FluidT::XsphType::enabled;
  static constexpr double inf() { return std::numeric_limits<double>::infinity(); }

  /// Scalars per particle record: x, v, a, a_ext (dim each), ρ, dρ/dt, p, m, and the
  /// XSPH correction (dim) where the fluid has one; then the id.
  static constexpr std::size_t record_scalars() { return 4 * dim + 4 + (with_xsph ? dim : 0); }
  static constexpr std::size_t record_bytes() { return record_scalars() * sizeof(Scalar) + sizeof(Index); }

  static int longest_open_axis(const sph::Tank<Space>& tank) {
    int best = -1;
    for (int k = 0; k < dim; ++k) {
      if (tank.periodic[static_cast<std::size_t>(k)]) continue;
      if (best < 0 || tank.box.size()[k] > tank.box.size()[best]) best = k;
    }
    require(best >= 0, "mpi::DistributedFluid", "params.tank.periodic", "leave one axis non-periodic to cut slabs along",
            "every axis periodic");
    return best;
  }

  /// The rank whose region holds particle i of `p`.
  [[nodiscard]] int owner(const sph::Particles<Space>& p, Index i) const {
    if (!bisect_) {
      // bounds_[q] <= x < bounds_[q+1]
      const auto it = std::upper_bound(bounds_.begin() + 1, bounds_.end() - 1, static_cast<double>(p.x()(axis_, i)));
      return static_cast<int>(it - (bounds_.begin() + 1));
    }
    std::size_t n = 0;
    while (node_axis_[n] >= 0)
      n = static_cast<std::size_t>(
          node_child_[2 * n + (static_cast<double>(p.x()(node_axis_[n], i)) < node_cut_[n] ? 0 : 1)]);
    return node_child_[2 * n];
  }
  /// Whether particle i of `p` lies in rank q's halo zone (its region widened by the
  /// halo width on every side, outside the region).
  [[nodiscard]] bool in_halo_of(int q, const sph::Particles<Space>& p, Index i) const {
    bool inside = true;
    for (int c = 0; c < dim; ++c) {
      const double x = static_cast<double>(p.x()(c, i));
      const double b = region_lo_[static_cast<std::size_t>(q * dim + c)], e = region_hi_[static_cast<std::size_t>(q * dim + c)];
      if (x < b - halo_width_ || x >= e + halo_width_) return false;
      inside = inside && x >= b && x < e;
    }
    return !inside;
  }
  /// Whether particle i of `p` lies deeper than the halo width inside this rank's
  /// region, where no other rank's halo zone reaches (the regions do not overlap).
  [[nodiscard]] bool deep_inside(const sph::Particles<Space>& p, Index i) const {
    for (int c = 0; c < dim; ++c) {
      const double x = static_cast<double>(p.x()(c, i));
      if (x < region_lo_[static_cast<std::size_t>(rank_ * dim + c)] + halo_width_ ||
          x >= region_hi_[static_cast<std::size_t>(rank_ * dim + c)] - halo_width_)
        return false;
    }
    return true;
  }

  static std::vector<Index> first(Index n) {
    std::vector<Index> out(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = i;
    return out;
  }

  /// The particles `order` of `from`, every field, in that order.
  static sph::Particles<Space> subset(const sph::Particles<Space>& from, const std::vector<Index>& order) {
    const Index n = static_cast<Index>(order.size());
    sph::Particles<Space> out(n);
    SPHFEM_OMP_FOR
    for (Index k = 0; k < n; ++k) copy_particle(from, order[static_cast<std::size_t>(k)], out, k);
    return out;
  }
  static void copy_particle(const sph::Particles<Space>& from, Index i, sph::Particles<Space>& to, Index k) {
    to.x().col(k) = from.x().col(i);
    to.v().col(k) = from.v().col(i);
    to.a().col(k) = from.a().col(i);
    to.a_ext().col(k) = from.a_ext().col(i);
    to.rho()[k] = from.rho()[i];
    to.drho()[k] = from.drho()[i];
    to.p()[k] = from.p()[i];
    to.m()[k] = from.m()[i];
    to.id()[k] = from.id()[i];
  }
  /// The XSPH corrections of the fluid's particles `order` (dim each; none without XSPH).
  [[nodiscard]] std::vector<Scalar> xsph_of(const std::vector<Index>& order) const {
    std::vector<Scalar> out;
    if constexpr (with_xsph) {
      out.reserve(order.size() * dim);
      for (const Index i : order) {
        const Vector d = fluid_->xsph(i);
        for (int k = 0; k < dim; ++k) out.push_back(d[k]);
      }
    }
    return out;
  }
  /// The XSPH corrections of the fluid's first `n` particles, without an index list,
  /// in `xs_owned_` (kept between steps: no page of it is mapped afresh each step).
  const std::vector<Scalar>& xsph_of(Index n) {
    if constexpr (with_xsph) {
      xs_owned_.resize(static_cast<std::size_t>(n) * dim);
      SPHFEM_OMP_FOR
      for (Index i = 0; i < n; ++i) {
        const Vector d = fluid_->xsph(i);
        for (int k = 0; k < dim; ++k) xs_owned_[static_cast<std::size_t>(i) * dim + static_cast<std::size_t>(k)] = d[k];
      }
    }
    return xs_owned_;
  }

  /// Appends particle i of `p` (with its XSPH correction `xs`, dim values or none) as a record.
  static void pack(const sph::Particles<Space>& p, Index i, const Scalar* xs, std::vector<char>& out) {
    const std::size_t at = out.size();
    out.resize(at + record_bytes());
    pack_at(p, i, xs, out.data() + at);
  }
  /// Writes particle i of `p` (and `xs`, as `pack`) as a record at `to`; returns the end of it.
  static char* pack_at(const sph::Particles<Space>& p, Index i, const Scalar* xs, char* to) {
    Scalar rec[record_scalars()];
    std::size_t k = 0;
    for (int c = 0; c < dim; ++c) rec[k++] = p.x()(c, i);
    for (int c = 0; c < dim; ++c) rec[k++] = p.v()(c, i);
    for (int c = 0; c < dim; ++c) rec[k++] = p.a()(c, i);
    for (int c = 0; c < dim; ++c) rec[k++] = p.a_ext()(c, i);
    rec[k++] = p.rho()[i];
    rec[k++] = p.drho()[i];
    rec[k++] = p.p()[i];
    rec[k++] = p.m()[i];
    if constexpr (with_xsph)
      for (int c = 0; c < dim; ++c) rec[k++] = xs ? xs[c] : Scalar(0);
    const Index id = p.id()[i];
    std::memcpy(to, rec, sizeof(rec));
    std::memcpy(to + sizeof(rec), &id, sizeof(id));
    return to + record_bytes();
  }
  /// Particle i's XSPH correction in `xs` (dim per particle), or none.
  static const Scalar* xsph_at(const std::vector<Scalar>& xs, Index i) {
    return with_xsph && !xs.empty() ? xs.data() + static_cast<std::size_t>(i) * dim : nullptr;
  }
  /// The records of the first `n` particles of `p` (those inside any of `boxes` where
  /// it is given); with `xs`, their XSPH corrections from the fluid (a scratch it fills).
  [[nodiscard]] std::vector<char> pack_all(const sph::Particles<Space>& p, Index n,
                                           const std::span<const Box<Space>>* boxes, std::vector<Scalar>* xs) const {
    std::vector<char> out;
    if (!boxes) out.reserve(static_cast<std::size_t>(n) * record_bytes());
    for (Index i = 0; i < n; ++i) {
      if (boxes && std::none_of(boxes->begin(), boxes->end(), [&](const Box<Space>& b) { return b.contains(p.x().col(i)); }))
        continue;
      const Scalar* xi = nullptr;
      if (xs) {
        const Vector d = fluid_->xsph(i);
        xs->assign(d.data(), d.data() + dim);
        xi = xs->data();
      }
      pack(p, i, xi, out);
    }
    return out;
  }
  /// `mine` from every rank, in rank order, on `root` (every rank when `root` < 0).
  [[nodiscard]] std::vector<char> gather_bytes(const std::vector<char>& mine, int root) const {
    if (ranks_ == 1) return mine;
    const int n = static_cast<int>(mine.size());
    std::vector<int> counts(static_cast<std::size_t>(ranks_)), displs(static_cast<std::size_t>(ranks_));
    if (root < 0)
      detail::check(MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_), "MPI_Allgather");
    else
      detail::check(MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, root, comm_), "MPI_Gather");
    std::vector<char> all;
    if (root < 0 || rank_ == root) {
      int at = 0;
      for (int q = 0; q < ranks_; ++q) displs[static_cast<std::size_t>(q)] = at, at += counts[static_cast<std::size_t>(q)];
      all.resize(static_cast<std::size_t>(at));
    }
    if (root < 0)
      detail::check(MPI_Allgatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, comm_),
                    "MPI_Allgatherv");
    else
      detail::check(MPI_Gatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, root, comm_),
                    "MPI_Gatherv");
    return all;
  }
  /// The particles of `bytes`, sorted by id (none on a rank other than `root` ≥ 0),
  /// and their XSPH corrections in `xsph` where it is given.
  [[nodiscard]] sph::Particles<Space> unpack_sorted(const std::vector<char>& bytes, int root,
                                                    std::vector<Scalar>* xsph) const {
    if (xsph) xsph->clear();
    if (root >= 0 && rank_ != root) return sph::Particles<Space>(0);
    sph::Particles<Space> all(0);
    std::vector<Scalar> xs;
    unpack(bytes.data(), static_cast<Index>(bytes.size() / record_bytes()), all, xs);
    std::vector<Index> order = first(all.size());
    const auto id = all.id();
    std::sort(order.begin(), order.end(), [&](Index a, Index b) { return id[a] < id[b]; });
    if (xsph && with_xsph) {
      xsph->resize(xs.size());
      for (std::size_t k = 0; k < order.size(); ++k)
        for (int c = 0; c < dim; ++c)
          (*xsph)[k * dim + static_cast<std::size_t>(c)] = xs[static_cast<std::size_t>(order[k]) * dim + static_cast<std::size_t>(c)];
    }
    return subset(all, order);
  }
  /// Appends `count` records from `data` to `to` (and their XSPH corrections to `xs`,
  /// which holds dim values per particle of `to`, or none without XSPH).
  static void unpack(const char* data, Index count, sph::Particles<Space>& to, std::vector<Scalar>& xs) {
    const Index base = to.size();
    to.resize(base + count);
    if constexpr (with_xsph) xs.resize(static_cast<std::size_t>(base + count) * dim);
    unpack_into(data, count, to, base, xs);
  }
  /// Writes `count` records from `data` into particles [at, at + count) of `to` (sized
  /// already) and their XSPH corrections into `xs` (sized already, or empty without XSPH).
  static void unpack_into(const char* data, Index count, sph::Particles<Space>& to, Index at, std::vector<Scalar>& xs) {
    SPHFEM_OMP_FOR
    for (Index r = 0; r < count; ++r) {
      Scalar rec[record_scalars()];
      Index id;
      const char* from = data + static_cast<std::size_t>(r) * record_bytes();
      std::memcpy(rec, from, sizeof(rec));
      std::memcpy(&id, from + sizeof(rec), sizeof(id));
      const Index i = at + r;
      std::size_t k = 0;
      for (int c = 0; c < dim; ++c) to.x()(c, i) = rec[k++];
      for (int c = 0; c < dim; ++c) to.v()(c, i) = rec[k++];
      for (int c = 0; c < dim; ++c) to.a()(c, i) = rec[k++];
      for (int c = 0; c < dim; ++c) to.a_ext()(c, i) = rec[k++];
      to.rho()[i] = rec[k++];
      to.drho()[i] = rec[k++];
      to.p()[i] = rec[k++];
      to.m()[i] = rec[k++];
      if constexpr (with_xsph)
        for (int c = 0; c < dim; ++c) xs[static_cast<std::size_t>(i) * dim + static_cast<std::size_t>(c)] = rec[k++];
      to.id()[i] = id;
    }
  }

  /// New regions for the particles `p` of this rank with their `weight`s (collective):
  /// slabs or bisection as the decomposition says. With `now` >= 0 (the measured
  /// imbalance, max/mean − 1) the new regions are taken only when they predict at most
  /// half of it: a cut at bin edges cannot balance finer than one bin, and cutting
  /// again for nothing would move particles every check. Returns whether they changed.
  bool cut(const sph::Particles<Space>& p, const std::vector<double>& weight, double now = -1) {
    return bisect_ ? cut_bisection(p, weight, now) : cut_slabs(p, weight, now);
  }

  /// The bin of coordinate x on axis c: bins one support radius wide from the tank's
  /// lower corner (so a cut is a cell edge), the outer ones open-ended.
  [[nodiscard]] Index bin_of(double x, int c, Index bins) const {
    return std::clamp<Index>(static_cast<Index>(std::floor((x - static_cast<double>(params_.tank.box.lo[c])) / bin_)), 0,
                             bins - 1);
  }
  /// The position of bin edge b on axis c, m.
  [[nodiscard]] double edge_at(int c, Index b) const {
    return static_cast<double>(params_.tank.box.lo[c]) + static_cast<double>(b) * bin_;
  }
  [[nodiscard]] Index bins_on(int c) const {
    return std::max<Index>(1, static_cast<Index>(std::ceil(static_cast<double>(params_.tank.box.size()[c]) / bin_)));
  }
  /// Where to cut bins `w` so that the weight below the cut is nearest `target`: the
  /// bin edge index and that weight, walking on from edge `b` with weight `acc` below it.
  /// Whether new regions with these predicted `loads` are worth taking against the
  /// measured imbalance `now` (max/mean − 1; < 0: always): when they promise at most
  /// half of it.
  [[nodiscard]] static bool worth_recut(const std::vector<double>& loads, double now) {
    double total = 0;
    for (const double l : loads) total += l;
    const double mean = total / static_cast<double>(loads.size());
    const double predicted = mean > 0 ? *std::max_element(loads.begin(), loads.end()) / mean - 1 : 0;
    return now < 0 || predicted <= 0.5 * now;
  }
  static std::pair<Index, double> quantile_edge(const double* w, Index bins, double target, Index b = 0, double acc = 0) {
    while (b < bins && acc + w[b] <= target) acc += w[b++];
    // Between the two edges of bin b, the one whose cumulative weight is nearer the target.
    if (b < bins && target - acc > acc + w[b] - target) acc += w[b++];
    return {b, acc};
  }

  /// Slab bounds at the quantiles of the particles' weights along the axis, over bins
  /// one support radius wide (so a slab edge is a cell edge), summed over the ranks.
  bool cut_slabs(const sph::Particles<Space>& p, const std::vector<double>& weight, double now) {
    const Index bins = bins_on(axis_);
    std::vector<double> w(static_cast<std::size_t>(bins), 0.0);
    for (Index i = 0; i < p.size(); ++i)
      w[static_cast<std::size_t>(bin_of(static_cast<double>(p.x()(axis_, i)), axis_, bins))] += weight[static_cast<std::size_t>(i)];
    detail::check(MPI_Allreduce(MPI_IN_PLACE, w.data(), static_cast<int>(bins), MPI_DOUBLE, MPI_SUM, comm_), "MPI_Allreduce");
    double total = 0;
    for (const double v : w) total += v;
    std::vector<double> cut(static_cast<std::size_t>(ranks_) + 1, 0.0);
    cut.front() = -inf();
    cut.back() = inf();
    std::vector<double> load(static_cast<std::size_t>(ranks_), 0.0);
    double acc = 0;
    Index b = 0;
    for (int q = 1; q < ranks_; ++q) {
      const double before = acc;
      std::tie(b, acc) = quantile_edge(w.data(), bins, total * q / ranks_, b, acc);
      cut[static_cast<std::size_t>(q)] = std::max(cut[static_cast<std::size_t>(q) - 1], edge_at(axis_, b));
      load[static_cast<std::size_t>(q) - 1] = acc - before;
    }
    load.back() = total - acc;
    if (!worth_recut(load, now)) return false;
    bounds_ = std::move(cut);
    region_lo_.assign(static_cast<std::size_t>(ranks_ * dim), -inf());
    region_hi_.assign(static_cast<std::size_t>(ranks_ * dim), inf());
    for (int q = 0; q < ranks_; ++q) {
      region_lo_[static_cast<std::size_t>(q * dim + axis_)] = bounds_[static_cast<std::size_t>(q)];
      region_hi_[static_cast<std::size_t>(q * dim + axis_)] = bounds_[static_cast<std::size_t>(q) + 1];
    }
    build_graph();
    return true;
  }

  /// Recursive bisection (collective): the root part holds every rank and all space.
  /// Level by level, each part of more than one rank takes the longest extent of its
  /// particles over the non-periodic axes (two parts of the same particles cut alike on
  /// every rank, because the extents and the weights are sums over the ranks), gives
  /// its lower ⌊n/2⌋ ranks the weight below the bin edge nearest that share, and the
  /// rest the weight above. Two reductions per level, log₂ P levels.
  bool cut_bisection(const sph::Particles<Space>& p, const std::vector<double>& weight, double now) {
    std::vector<int> axis{-1}, child{0, ranks_};  // a part: its axis, then [first rank, end rank) until cut
    std::vector<double> at{0}, lo(dim, -inf()), hi(dim, inf()), load{0};
    std::vector<std::size_t> part_of(static_cast<std::size_t>(p.size()), 0);
    std::vector<std::size_t> active;
    if (ranks_ > 1) active.push_back(0);
    while (!active.empty()) {
      const std::size_t k = active.size();
      std::vector<int> slot(axis.size(), -1);
      for (std::size_t s = 0; s < k; ++s) slot[active[s]] = static_cast<int>(s);
      // The particles' extent in each active part: max of (−x, x) per axis.
      std::vector<double> ext(k * 2 * dim, -inf());
      for (Index i = 0; i < p.size(); ++i) {
        const int s = slot[part_of[static_cast<std::size_t>(i)]];
        if (s < 0) continue;
        for (int c = 0; c < dim; ++c) {
          const double x = static_cast<double>(p.x()(c, i));
          double* e = ext.data() + static_cast<std::size_t>(s) * 2 * dim;
          e[2 * c] = std::max(e[2 * c], -x);
          e[2 * c + 1] = std::max(e[2 * c + 1], x);
        }
      }
      detail::check(MPI_Allreduce(MPI_IN_PLACE, ext.data(), static_cast<int>(ext.size()), MPI_DOUBLE, MPI_MAX, comm_),
                    "MPI_Allreduce");
      std::vector<int> along(k, -1);
      std::vector<std::size_t> offset(k + 1, 0);
      for (std::size_t s = 0; s < k; ++s) {
        double longest = -1;
        for (int c = 0; c < dim; ++c) {
          if (params_.tank.periodic[static_cast<std::size_t>(c)]) continue;
          const double span = ext[s * 2 * dim + 2 * c + 1] + ext[s * 2 * dim + 2 * c];  // max − min (−∞: no particle)
          if (along[s] < 0 || span > longest) along[s] = c, longest = span;
        }
        offset[s + 1] = offset[s] + static_cast<std::size_t>(bins_on(along[s]));
      }
      // Each part's weights over the bins of its axis, summed over the ranks.
      std::vector<double> w(offset[k], 0.0);
      for (Index i = 0; i < p.size(); ++i) {
        const int s = slot[part_of[static_cast<std::size_t>(i)]];
        if (s < 0) continue;
        const std::size_t u = static_cast<std::size_t>(s);
        const int c = along[u];
        const Index bins = static_cast<Index>(offset[u + 1] - offset[u]);
        w[offset[u] + static_cast<std::size_t>(bin_of(static_cast<double>(p.x()(c, i)), c, bins))] +=
            weight[static_cast<std::size_t>(i)];
      }
      detail::check(MPI_Allreduce(MPI_IN_PLACE, w.data(), static_cast<int>(w.size()), MPI_DOUBLE, MPI_SUM, comm_),
                    "MPI_Allreduce");
      std::vector<std::size_t> next;
      for (std::size_t s = 0; s < k; ++s) {
        const std::size_t n = active[s];
        const int c = along[s];
        const Index bins = static_cast<Index>(offset[s + 1] - offset[s]);
        const double* ws = w.data() + offset[s];
        double total = 0;
        for (Index b = 0; b < bins; ++b) total += ws[b];
        const int r0 = child[2 * n], r1 = child[2 * n + 1], nl = (r1 - r0) / 2;
        const auto [edge, below] = quantile_edge(ws, bins, total * nl / (r1 - r0));
        const double x = std::clamp(edge_at(c, edge), lo[n * dim + static_cast<std::size_t>(c)],
                                    hi[n * dim + static_cast<std::size_t>(c)]);
        axis[n] = c;
        at[n] = x;
        // The two halves: [r0, r0 + nl) below the cut, [r0 + nl, r1) above.
        const int halves[2][2] = {{r0, r0 + nl}, {r0 + nl, r1}};
        const double loads[2] = {below, total - below};
        for (int side = 0; side < 2; ++side) {
          const std::size_t m = axis.size();
          axis.push_back(-1);
          at.push_back(0);
          child.push_back(halves[side][0]);
          child.push_back(halves[side][1]);
          load.push_back(loads[side]);
          for (int d = 0; d < dim; ++d) {
            const double l = lo[n * dim + static_cast<std::size_t>(d)], h = hi[n * dim + static_cast<std::size_t>(d)];
            lo.push_back(l);
            hi.push_back(h);
          }
          (side == 0 ? hi : lo)[m * dim + static_cast<std::size_t>(c)] = x;
          child[2 * n + static_cast<std::size_t>(side)] = static_cast<int>(m);
          if (halves[side][1] - halves[side][0] > 1) next.push_back(m);
        }
      }
      // Each particle of a cut part into the half that holds it.
      for (Index i = 0; i < p.size(); ++i) {
        const std::size_t n = part_of[static_cast<std::size_t>(i)];
        if (slot[n] < 0) continue;
        part_of[static_cast<std::size_t>(i)] =
            static_cast<std::size_t>(child[2 * n + (static_cast<double>(p.x()(axis[n], i)) < at[n] ? 0 : 1)]);
      }
      active = std::move(next);
    }
    // The leaves: their rank, region and predicted load.
    std::vector<double> region_lo(static_cast<std::size_t>(ranks_ * dim)), region_hi(region_lo.size());
    std::vector<double> leaf_load(static_cast<std::size_t>(ranks_), 0.0);
    for (std::size_t n = 0; n < axis.size(); ++n) {
      if (axis[n] >= 0) continue;
      const int q = child[2 * n];
      for (int d = 0; d < dim; ++d) {
        region_lo[static_cast<std::size_t>(q * dim + d)] = lo[n * dim + static_cast<std::size_t>(d)];
        region_hi[static_cast<std::size_t>(q * dim + d)] = hi[n * dim + static_cast<std::size_t>(d)];
      }
      leaf_load[static_cast<std::size_t>(q)] = load[n];
    }
    if (!worth_recut(leaf_load, now)) return false;
    node_axis_ = std::move(axis);
    node_cut_ = std::move(at);
    node_child_ = std::move(child);
    region_lo_ = std::move(region_lo);
    region_hi_ = std::move(region_hi);
    build_graph();
    return true;
  }

  /// The neighbour ranks (regions within two halo widths on every axis) and their graph communicator.
  void build_graph() {
    neighbours_.clear();
    for (int q = 0; q < ranks_; ++q) {
      if (q == rank_) continue;
      bool near = true;
      for (int c = 0; c < dim; ++c) {
        const std::size_t m = static_cast<std::size_t>(rank_ * dim + c), o = static_cast<std::size_t>(q * dim + c);
        near = near && region_lo_[o] - halo_width_ < region_hi_[m] + halo_width_ &&
               region_lo_[m] - halo_width_ < region_hi_[o] + halo_width_;
      }
      if (near) neighbours_.push_back(q);
    }
    if (graph_ != MPI_COMM_NULL) MPI_Comm_free(&graph_);
    const int k = static_cast<int>(neighbours_.size());
    detail::check(MPI_Dist_graph_create_adjacent(comm_, k, neighbours_.data(), MPI_UNWEIGHTED, k, neighbours_.data(),
                                                 MPI_UNWEIGHTED, MPI_INFO_NULL, 0, &graph_),
                  "MPI_Dist_graph_create_adjacent");
  }

  /// Sends every particle of `p` to its owner over the whole communicator (the start
  /// and a rebalance, when a particle's owner need not be a neighbour); `p` becomes
  /// this rank's owned particles, in sender-rank order.
  void redistribute(sph::Particles<Space>& p) {
    std::vector<std::vector<char>> out(static_cast<std::size_t>(ranks_));
    std::vector<Scalar> xs;
    for (Index i = 0; i < p.size(); ++i) pack(p, i, nullptr, out[static_cast<std::size_t>(owner(p, i))]);
    std::vector<char> received = transfer(out, true);
    sph::Particles<Space> mine(0);
    unpack(received.data(), static_cast<Index>(received.size() / record_bytes()), mine, xs);
    p = std::move(mine);
  }

  /// The per-step exchange: the first `owned_count` particles of `p` (with their XSPH
  /// corrections `xs`) are this rank's at the start of the step. Each goes to its
  /// owner now, and as a halo copy to every rank whose halo zone holds it (this one
  /// included). Returns the new local set, owned particles first (kept ones, then
  /// arrivals by source rank), then the halo; `xs_local_` gets their corrections.
  /// Every buffer it fills is a member, kept between steps.
  sph::Particles<Space> exchange_from(const sph::Particles<Space>& p, Index owned_count, const std::vector<Scalar>& xs) {
    const std::size_t k = neighbours_.size();
    std::vector<int> slot(static_cast<std::size_t>(ranks_), -1);
    for (std::size_t q = 0; q < k; ++q) slot[static_cast<std::size_t>(neighbours_[q])] = static_cast<int>(q);
    // Sort each owned particle into lists, chunk by chunk on the threads: kept, kept
    // as a halo copy (it left this region but not its halo zone), sent to its new
    // owner, sent as a halo copy. Chunks of a fixed size, joined in their order, give
    // the lists of one pass in index order on any thread count.
    const Index n_chunks = (owned_count + exchange_chunk - 1) / exchange_chunk;
    if (static_cast<Index>(chunks_.size()) < n_chunks) chunks_.resize(static_cast<std::size_t>(n_chunks));
    SPHFEM_PRAGMA(omp parallel for schedule(dynamic))
    for (Index c = 0; c < n_chunks; ++c) {
      ExchangeChunk& ch = chunks_[static_cast<std::size_t>(c)];
      ch.clear(k);
      const Index e = std::min(owned_count, (c + 1) * exchange_chunk);
      for (Index i = c * exchange_chunk; i < e; ++i) {
        if (deep_inside(p, i)) {
          ch.keep.push_back(i);
          continue;
        }
        const int to = owner(p, i);
        if (to == rank_) ch.keep.push_back(i);
        else {
          const int s = slot[static_cast<std::size_t>(to)];
          if (s < 0) {
            if (ch.stray < 0) ch.stray = i, ch.stray_to = to;
            continue;
          }
          ch.own[static_cast<std::size_t>(s)].push_back(i);
          if (in_halo_of(rank_, p, i)) ch.keep_halo.push_back(i);
        }
        for (std::size_t q = 0; q < k; ++q)
          if (neighbours_[q] != to && in_halo_of(neighbours_[q], p, i)) ch.halo[q].push_back(i);
      }
    }
    for (Index c = 0; c < n_chunks; ++c)
      if (const ExchangeChunk& ch = chunks_[static_cast<std::size_t>(c)]; ch.stray >= 0)
        run_failure("mpi::DistributedFluid", fluid_ ? fluid_->step_count() : 0, fluid_ ? fluid_->time() : 0.0,
                    sphfem::detail::cat("particle ", p.id()[ch.stray], " moved to rank ", ch.stray_to,
                                        "'s region, which is not a neighbour of rank ", rank_));
    // One send buffer: per neighbour the count of its owned records (so that the
    // receiver can split the message), its owned records, then its halo records.
    // Each chunk's records go to their place in it, on the threads.
    std::vector<int> sc(k), sd(k);
    std::vector<long long> n_own(k, 0);
    std::vector<std::size_t> own_at(static_cast<std::size_t>(n_chunks) * k), halo_at(own_at.size());
    std::size_t bytes = 0;
    for (std::size_t q = 0; q < k; ++q) {
      for (Index c = 0; c < n_chunks; ++c) n_own[q] += static_cast<long long>(chunks_[static_cast<std::size_t>(c)].own[q].size());
      sd[q] = static_cast<int>(bytes);
      std::size_t at_own = bytes + sizeof(long long), at_halo = at_own + static_cast<std::size_t>(n_own[q]) * record_bytes();
      for (Index c = 0; c < n_chunks; ++c) {
        own_at[static_cast<std::size_t>(c) * k + q] = at_own;
        halo_at[static_cast<std::size_t>(c) * k + q] = at_halo;
        at_own += chunks_[static_cast<std::size_t>(c)].own[q].size() * record_bytes();
        at_halo += chunks_[static_cast<std::size_t>(c)].halo[q].size() * record_bytes();
      }
      sc[q] = static_cast<int>(at_halo - bytes);
      bytes = at_halo;
    }
    send_.resize(bytes);
    for (std::size_t q = 0; q < k; ++q) std::memcpy(send_.data() + sd[q], &n_own[q], sizeof(long long));
    SPHFEM_PRAGMA(omp parallel for schedule(dynamic))
    for (Index c = 0; c < n_chunks; ++c) {
      const ExchangeChunk& ch = chunks_[static_cast<std::size_t>(c)];
      for (std::size_t q = 0; q < k; ++q) {
        char* to = send_.data() + own_at[static_cast<std::size_t>(c) * k + q];
        for (const Index i : ch.own[q]) to = pack_at(p, i, xsph_at(xs, i), to);
        to = send_.data() + halo_at[static_cast<std::size_t>(c) * k + q];
        for (const Index i : ch.halo[q]) to = pack_at(p, i, xsph_at(xs, i), to);
      }
    }
    // The kept and kept-as-halo lists, joined.
    std::vector<Index>& keep = keep_;
    std::vector<Index>& keep_halo = keep_halo_;
    keep.clear(), keep_halo.clear();
    for (Index c = 0; c < n_chunks; ++c) {
      const ExchangeChunk& ch = chunks_[static_cast<std::size_t>(c)];
      keep.insert(keep.end(), ch.keep.begin(), ch.keep.end());
      keep_halo.insert(keep_halo.end(), ch.keep_halo.begin(), ch.keep_halo.end());
    }
    // What arrives is split per source below; record the receive layout.
    transfer_buffer(send_, sc, sd, false, recv_);
    const std::vector<char>& recv = recv_;
    // The new set, sized once: kept owned, arrivals by source, own former particles
    // now in the halo zone, halo copies by source.
    std::vector<Index> own_in(k), halo_in(k);
    Index arrived = 0, halo_recv = 0;
    for (std::size_t q = 0; q < k; ++q) {
      long long n_arrived;
      std::memcpy(&n_arrived, recv.data() + recv_at_[q], sizeof(n_arrived));
      own_in[q] = static_cast<Index>(n_arrived);
      halo_in[q] = static_cast<Index>((recv_size_[q] - sizeof(n_arrived)) / record_bytes()) - own_in[q];
      arrived += own_in[q];
      halo_recv += halo_in[q];
    }
    const Index n_keep = static_cast<Index>(keep.size()), owned_now = n_keep + arrived;
    const Index total = owned_now + static_cast<Index>(keep_halo.size()) + halo_recv;
    // Into the storage of the set before last (handed back by the fluid), so that no
    // step allocates and clears its particle arrays afresh.
    sph::Particles<Space> local = std::move(spare_);
    local.resize(total);
    std::vector<Scalar>& xl = xs_local_;  // every entry is written below
    xl.resize(with_xsph ? static_cast<std::size_t>(total) * dim : 0);
    const auto take = [&](const std::vector<Index>& from, Index at) {
      const Index m = static_cast<Index>(from.size());
      SPHFEM_OMP_FOR
      for (Index r = 0; r < m; ++r) {
        const Index i = from[static_cast<std::size_t>(r)];
        copy_particle(p, i, local, at + r);
        if constexpr (with_xsph)
          for (int c = 0; c < dim; ++c)
            xl[static_cast<std::size_t>(at + r) * dim + static_cast<std::size_t>(c)] =
                xs.empty() ? Scalar(0) : xs[static_cast<std::size_t>(i) * dim + static_cast<std::size_t>(c)];
      }
    };
    take(keep, 0);
    Index at = n_keep;
    for (std::size_t q = 0; q < k; ++q) {
      unpack_into(recv.data() + recv_at_[q] + sizeof(long long), own_in[q], local, at, xl);
      at += own_in[q];
    }
    if (sort_owned_) sort_by_cell(local, xl, 0, owned_now);
    take(keep_halo, owned_now);
    at = owned_now + static_cast<Index>(keep_halo.size());
    for (std::size_t q = 0; q < k; ++q) {
      const char* from = recv.data() + recv_at_[q] + sizeof(long long) + static_cast<std::size_t>(own_in[q]) * record_bytes();
      unpack_into(from, halo_in[q], local, at, xl);
      at += halo_in[q];
    }
    if (sort_owned_) {
      sort_by_cell(local, xl, owned_now, local.size());
      since_sort_ = 0;
    }
    sort_owned_ = false;
    owned_ = owned_now;
    stats_.migrated += arrived;
    stats_.owned = owned_;
    stats_.halo = local.size() - owned_;
    return local;
  }

  /// Sends `out[q]` to destination q and returns what arrived, concatenated in source
  /// order (`recv_at_`, `recv_size_` say where each source's bytes lie): over the
  /// neighbour graph (the per-step exchange, timed), or with `whole` to every rank of
  /// the communicator (the start and a rebalance, when a particle's new owner need not
  /// be a neighbour).
  std::vector<char> transfer(const std::vector<std::vector<char>>& out, bool whole = false) {
    const std::size_t k = out.size();
    std::vector<int> sc(k), sd(k);
    std::vector<char> send;
    for (std::size_t q = 0; q < k; ++q) {
      sd[q] = static_cast<int>(send.size());
      sc[q] = static_cast<int>(out[q].size());
      send.insert(send.end(), out[q].begin(), out[q].end());
    }
    std::vector<char> recv;
    transfer_buffer(send, sc, sd, whole, recv);
    return recv;
  }
  /// The same for a send buffer laid out already, `sc[q]` bytes from `sd[q]` to
  /// destination q, into `recv` (resized; its contents are overwritten). The time in
  /// the MPI calls goes to `transfer_s_`.
  void transfer_buffer(const std::vector<char>& send, const std::vector<int>& sc, const std::vector<int>& sd, bool whole,
                       std::vector<char>& recv) {
    const std::size_t k = sc.size();
    std::vector<int> rc(k), rd(k);
    const auto t0 = std::chrono::steady_clock::now();
    if (whole) detail::check(MPI_Alltoall(sc.data(), 1, MPI_INT, rc.data(), 1, MPI_INT, comm_), "MPI_Alltoall");
    else detail::check(MPI_Neighbor_alltoall(sc.data(), 1, MPI_INT, rc.data(), 1, MPI_INT, graph_), "MPI_Neighbor_alltoall");
    int at = 0;
    for (std::size_t q = 0; q < k; ++q) rd[q] = at, at += rc[q];
    recv.resize(static_cast<std::size_t>(at));
    if (whole)
      detail::check(MPI_Alltoallv(send.data(), sc.data(), sd.data(), MPI_BYTE, recv.data(), rc.data(), rd.data(), MPI_BYTE,
                                  comm_),
                    "MPI_Alltoallv");
    else
      detail::check(MPI_Neighbor_alltoallv(send.data(), sc.data(), sd.data(), MPI_BYTE, recv.data(), rc.data(), rd.data(),
                                           MPI_BYTE, graph_),
                    "MPI_Neighbor_alltoallv");
    transfer_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    recv_at_.assign(rd.begin(), rd.end());
    recv_size_.assign(rc.begin(), rc.end());
    stats_.bytes_sent += static_cast<long long>(send.size());
  }

  /// Sorts particles [b, e) of `p` (and their corrections) by the fluid's cell (stable), for memory locality.
  void sort_by_cell(sph::Particles<Space>& p, std::vector<Scalar>& xs, Index b, Index e) {
    if (e - b < 2) return;
    const Scalar r = fluid_ ? fluid_->support() : Scalar(bin_);
    const Vector lo = params_.tank.box.lo - Vector::Constant(r);
    const Vector span = params_.tank.box.size() + Vector::Constant(2 * r);
    std::vector<Index> key(static_cast<std::size_t>(e - b)), order(static_cast<std::size_t>(e - b));
    for (Index i = b; i < e; ++i) {
      Index lin = 0;
      for (int c = dim - 1; c >= 0; --c) {
        const Index cells = std::max<Index>(1, static_cast<Index>(std::ceil(span[c] / r)));
        const Index cc = std::clamp<Index>(static_cast<Index>(std::floor((p.x()(c, i) - lo[c]) / r)), 0, cells - 1);
        lin = lin * cells + cc;
      }
      key[static_cast<std::size_t>(i - b)] = lin;
      order[static_cast<std::size_t>(i - b)] = i;
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](Index x, Index y) { return key[static_cast<std::size_t>(x - b)] < key[static_cast<std::size_t>(y - b)]; });
    sph::Particles<Space> part = subset(p, order);
    std::vector<Scalar> xp;
    if constexpr (with_xsph) {
      xp.resize(static_cast<std::size_t>(e - b) * dim);
      for (std::size_t k = 0; k < order.size(); ++k)
        for (int c = 0; c < dim; ++c) xp[k * dim + static_cast<std::size_t>(c)] = xs[static_cast<std::size_t>(order[k]) * dim + static_cast<std::size_t>(c)];
    }
    for (Index k = 0; k < e - b; ++k) copy_particle(part, k, p, b + k);
    if constexpr (with_xsph) std::copy(xp.begin(), xp.end(), xs.begin() + static_cast<std::ptrdiff_t>(b) * dim);
  }

  /// The per-step exchange (or, with `per_step` false, a recut's, which the exchange
  /// figures leave out but its bytes) and the hand-over to the fluid.
  /// `p`'s first `owned_count` particles are this rank's (`p` may be the fluid's own
  /// particles: it is read before the fluid gets the new set).
  void exchange_and_replace(const sph::Particles<Space>& p, Index owned_count, const std::vector<Scalar>& xs,
                            bool per_step = true) {
    const auto t0 = std::chrono::steady_clock::now();
    sph::Particles<Space> local = exchange_from(p, owned_count, xs);
    std::string failure;
    try {
      spare_ = fluid_->replace_particles(std::move(local), xs_local_, owned_);
    } catch (const std::exception& e) {
      failure = e.what();
    }
    const auto t1 = std::chrono::steady_clock::now();
    agree_or_throw(failure);
    const auto t2 = std::chrono::steady_clock::now();
    if (!per_step) return;
    stats_.exchange_s += std::chrono::duration<double>(t2 - t0).count();
    stats_.exchange_mpi_s += transfer_s_ + std::chrono::duration<double>(t2 - t1).count();
    ++stats_.exchanges;
  }

  /// Stops the run when a step of `dt` could move two particles closer by more than
  /// the halo margin: 2 (Δt max|v + δv| + Δt²/2 max|a + a_ext|) over every rank.
  void check_motion(Scalar dt) const {
    double reach = 0;
    const auto& p = fluid_->particles();
    SPHFEM_PRAGMA(omp parallel for schedule(static) reduction(max : reach))
    for (Index i = 0; i < owned_; ++i) {
      const double v = static_cast<double>((p.v().col(i) + fluid_->xsph(i)).norm());
      const double a = static_cast<double>((p.a().col(i) + p.a_ext().col(i)).norm());
      reach = std::max(reach, static_cast<double>(dt) * v + 0.5 * static_cast<double>(dt) * static_cast<double>(dt) * a);
    }
    reach = max(reach);
    if (2 * reach > margin_)
      run_failure("mpi::DistributedFluid", fluid_->step_count(), fluid_->time(),
                  sphfem::detail::cat("a step of ", dt, " s moves particles up to ", reach, " m, more than half the halo margin (",
                                      margin_, " m); lower the CFL number or raise Decomposition::margin"));
  }

  /// Every `rebalance_every` steps, before the step: the imbalance of the measured
  /// work, and new regions (weighted quantiles) when it exceeds `rebalance_above`,
  /// with their halos.
  void check_balance() {
    since_check_ = 0;
    const bool by_count = decomposition_.balance == Balance::count;
    const double mine = by_count ? static_cast<double>(owned_) : window_s_;
    window_s_ = 0;
    const double most = max(mine), total = sum(mine);
    const double mean = total / ranks_;
    stats_.last_imbalance = mean > 0 ? most / mean - 1 : 0;
    if (!(stats_.last_imbalance > decomposition_.rebalance_above)) return;
    // Each owned particle weighs its rank's work per particle.
    const double per = owned_ > 0 ? mine / static_cast<double>(owned_) : 0.0;
    sph::Particles<Space> owned = subset(fluid_->particles(), first(owned_));
    const std::vector<Scalar> xs = xsph_of(owned_);
    std::vector<double> weight(static_cast<std::size_t>(owned_), per);
    if (!cut(owned, weight, stats_.last_imbalance)) return;
    // Particles whose owner changed go over the whole communicator, with their corrections.
    std::vector<std::vector<char>> out(static_cast<std::size_t>(ranks_));
    for (Index i = 0; i < owned.size(); ++i)
      pack(owned, i, with_xsph ? xs.data() + static_cast<std::size_t>(i) * dim : nullptr,
           out[static_cast<std::size_t>(owner(owned, i))]);
    std::vector<char> received = transfer(out, true);
    sph::Particles<Space> mine_now(0);
    std::vector<Scalar> xn;
    unpack(received.data(), static_cast<Index>(received.size() / record_bytes()), mine_now, xn);
    Index fewest = mine_now.size();
    fewest = -max(-fewest);
    require(fewest > 0, "mpi::DistributedFluid", "rebalance", "leave every rank some particles", "an empty region");
    owned_ = mine_now.size();
    sort_owned_ = true;
    ++stats_.rebalances;
    spare_ = fluid_->replace_particles(std::move(mine_now), xn);
    exchange_and_replace(fluid_->particles(), owned_, xsph_of(owned_), false);
  }

  /// Owned particles per chunk of the exchange's sorting (a fixed size: the lists are
  /// the same on any thread count).
  static constexpr Index exchange_chunk = 2048;
  /// One chunk's lists (kept for the next exchange, so that no step allocates them anew).
  struct ExchangeChunk {
    std::vector<Index> keep, keep_halo;
    std::vector<std::vector<Index>> own, halo;  // per neighbour: to its new owner, as a halo copy
    Index stray = -1;                           // the first particle whose owner is no neighbour
    int stray_to = -1;
    void clear(std::size_t neighbours) {
      keep.clear(), keep_halo.clear();
      own.resize(neighbours), halo.resize(neighbours);
      for (auto& l : own) l.clear();
      for (auto& l : halo) l.clear();
      stray = -1, stray_to = -1;
    }
  };

  MPI_Comm comm_;
  MPI_Comm graph_ = MPI_COMM_NULL;
  int rank_ = 0, ranks_ = 1;
  sph::FluidParams<Space> params_;
  Decomposition decomposition_;
  std::optional<FluidT> fluid_;
  int axis_ = 0;
  bool bisect_ = false;
  double halo_width_ = 0, margin_ = 0, bin_ = 0;
  std::vector<double> bounds_;  // slabs: ranks + 1 bounds along axis_
  // Bisection: part n is cut on node_axis_[n] at node_cut_[n] into parts node_child_[2n]
  // (below) and node_child_[2n + 1]; a leaf has axis −1 and its rank in node_child_[2n].
  std::vector<int> node_axis_, node_child_;
  std::vector<double> node_cut_;
  std::vector<double> region_lo_, region_hi_;  // rank q's region: [q·dim, (q + 1)·dim)
  std::vector<int> neighbours_;
  std::vector<std::size_t> recv_at_, recv_size_;
  Index owned_ = 0;
  ExchangeStats stats_;
  sph::Particles<Space> spare_{0};  // the fluid's previous particle set, reused by the next exchange
  // The exchange's buffers, kept between steps so that no step maps their pages afresh.
  std::vector<ExchangeChunk> chunks_;
  std::vector<Index> keep_, keep_halo_;
  std::vector<char> send_, recv_;
  std::vector<Scalar> xs_owned_, xs_local_;
  double transfer_s_ = 0;  // the last transfer's time in MPI calls, s
  double window_s_ = 0;
  double gravity_work_ = 0;  // see gravity_work()
  int since_check_ = 0, since_sort_ = 0;
  bool sort_owned_ = false;
  bool graph_stale_ = false;  // the bounds were read from a checkpoint: rebuild the graph at the next step
};

/// `sph::fluid_energy` of a distributed fluid: the sums over every rank's owned
/// particles, J (2-D: per m). Collective; found by argument-dependent lookup where
/// generic code calls `fluid_energy(fluid)` after `using sph::fluid_energy`
/// (contact::CoupledMonitor).
template <class FluidT>
[[nodiscard]] sph::FluidEnergy fluid_energy(const DistributedFluid<FluidT>& fluid) {
  const sph::FluidEnergy mine = sph::fluid_energy(fluid.local(), fluid.owned());
  return {.kinetic = fluid.sum(mine.kinetic), .potential = fluid.sum(mine.potential), .internal = fluid.sum(mine.internal)};
}

/// `sph::releasable_energy` of a distributed fluid, J: its formula on the global
/// sums and the globally lowest particle. Collective.
template <class FluidT>
[[nodiscard]] double releasable_energy(const DistributedFluid<FluidT>& fluid) {
  const sph::FluidEnergy e = fluid_energy(fluid);
  const auto g = fluid.gravity();
  const auto& pa = fluid.local().particles();
  double lowest = std::numeric_limits<double>::infinity(), mass = 0, height = 0;
  for (Index i = 0; i < fluid.owned(); ++i) {
    const double hi = -static_cast<double>(g.dot(pa.x().col(i))), mi = static_cast<double>(pa.m()[i]);
    lowest = std::min(lowest, hi);
    mass += mi;
    height += mi * hi;
  }
  lowest = -fluid.max(-lowest);
  return sph::detail::releasable(e, fluid.sum(height) - fluid.sum(mass) * lowest);
}

/// `sph::step_limits` of a distributed fluid: this rank's, with the speed and
/// acceleration maxima taken over every rank. Collective.
template <class FluidT>
[[nodiscard]] sph::StepLimits step_limits(const DistributedFluid<FluidT>& fluid, double expected_speed = -1) {
  sph::StepLimits l = sph::step_limits(fluid.local(), expected_speed);
  l.speed = fluid.max(l.speed);
  l.acceleration = fluid.max(l.acceleration);
  const auto parts = sph::step_limit_parts(l.courant, l.h, l.c0, l.speed, l.acceleration, l.viscous_step);
  l.acoustic = parts.acoustic;
  l.force = parts.force;
  l.viscous = parts.viscous;
  return l;
}

}  // namespace sphfem::mpi
