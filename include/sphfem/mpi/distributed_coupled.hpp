#pragma once
/// \file
/// The coupled fluid-structure step on MPI ranks (optional: needs MPI, target
/// `sphfem::mpi`). The fluid is a `DistributedFluid`; the structure, small beside it,
/// is replicated: every rank holds the same `fem::Solver`, takes the same steps with
/// the same loads and so keeps the same bits. Inside each fluid step's hook:
///
/// 1. every rank sends every other its owned particles near the structure (within
///    the contact search's reach of the structure's bounding box, plus two particle
///    spacings for the motion of particles and structure within the step): the
///    `ContactNeighbourhood`, sorted by id, the same on every rank;
/// 2. every rank runs the coupling's exchange (`contact::ContactMechanics`: search,
///    contact solve, structure solves) on that neighbourhood, the same on every rank;
/// 3. every rank writes the result (the contact impulse or a_ext) back to its local
///    particles, owned and halo copies alike, by id.
///
/// The neighbourhood is gathered once per step, so the exchange's passes see only
/// it: the step stops with an error when the structure's boundary moved more than one
/// particle spacing during the passes, which would take the search outside it. A
/// particle's own motion within a step is bounded by the fluid's step limits to a
/// small fraction of h, well inside the second spacing.
///
/// Because the neighbourhood is ordered by id, not by the fluid's cells, the contact
/// solve sums in another order than `contact::CoupledSystem` does in one process:
/// a one-rank run agrees with the single-process one to round-off, not bit for bit,
/// and 2 and 4 ranks add the fluid's own round-off (distributed_fluid.hpp). The
/// measured agreement is in docs/distributed.md.

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <sphfem/contact/contact_mechanics.hpp>
#include <sphfem/contact/coupled.hpp>
#include <sphfem/contact/coupling.hpp>
#include <sphfem/core/box.hpp>
#include <sphfem/core/error.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/mpi/distributed_fluid.hpp>
#include <sphfem/sph/particles.hpp>

namespace sphfem::mpi {

/// The fluid particles near a structure, gathered from every rank and sorted by id:
/// the stand-in fluid (`contact::ContactFluid`) that a contact exchange runs on when
/// the fluid is distributed. Its `predicted_position` is `sph::Fluid`'s formula on the
/// owners' fields, so it gives the owners' bits.
template <class FluidT>
class ContactNeighbourhood {
 public:
  using Space = typename FluidT::Space;
  using Scalar = typename Space::Scalar;
  using Vector = typename Space::Vector;
  using IntegratorType = typename FluidT::IntegratorType;
  static constexpr int dim = Space::dim;

  /// Gathers (collective over `fluid`'s communicator) every rank's owned particles
  /// inside `region` (m), in id order, with their XSPH corrections.
  void gather(const DistributedFluid<FluidT>& fluid, const Box<Space>& region) {
    particles_ = fluid.gather_in(region, -1, &xsph_);
    dx_ = fluid.local().spacing();
  }

  /// The particles (fields as the owners had them at the gather, then as the exchange left them).
  [[nodiscard]] sph::Particles<Space>& particles() { return particles_; }
  /// The same, read-only.
  [[nodiscard]] const sph::Particles<Space>& particles() const { return particles_; }
  /// Particle spacing dx of the fluid, m.
  [[nodiscard]] Scalar spacing() const { return dx_; }
  /// Where particle i will be after a step of `dt` (s), m: `sph::Fluid::predicted_position`.
  [[nodiscard]] Vector predicted_position(Index i, Scalar dt) const {
    return FluidT::predict_position(particles_.x().col(i), particles_.v().col(i), particles_.a().col(i),
                                    particles_.a_ext().col(i), xsph(i), dt);
  }
  /// The XSPH correction of particle i, m/s (zero without XSPH).
  [[nodiscard]] Vector xsph(Index i) const {
    if (xsph_.empty()) return Vector::Zero();
    return Eigen::Map<const Vector>(xsph_.data() + static_cast<std::size_t>(i) * dim);
  }
  /// The position in `particles()` of the particle with id `id`, or −1.
  [[nodiscard]] Index find(Index id) const {
    const auto ids = particles_.id();
    const Index* b = ids.data();
    const Index* e = b + particles_.size();
    const Index* it = std::lower_bound(b, e, id);
    return (it != e && *it == id) ? static_cast<Index>(it - b) : Index(-1);
  }

 private:
  sph::Particles<Space> particles_;
  std::vector<Scalar> xsph_;
  Scalar dx_ = 0;
};

/// A `DistributedFluid` coupled to a structure replicated on every rank, by contact
/// mechanics (see the file comment); `contact::CoupledSystem` for one process. Holds
/// references: `fluid` and `structure` must outlive it. Every rank must build the same
/// structure and make the same calls; every member is collective unless it says
/// otherwise.
template <class FluidT, contact::CoupledStructure Structure,
          class C = contact::ContactMechanics<typename FluidT::Space>>
  requires contact::Coupling<C, ContactNeighbourhood<FluidT>, Structure> &&
           requires(const C& c) { c.params().contact_radius; }
class DistributedCoupledSystem {
 public:
  using Space = typename FluidT::Space;
  using Scalar = typename Space::Scalar;
  using Vector = typename Space::Vector;
  using VectorX = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Record = contact::CoupledStepRecord<Space>;
  static constexpr int dim = Space::dim;

  /// Couples `fluid` and `structure`. Throws `std::invalid_argument` on bad params or
  /// a coupling that refuses the fluid's integrator.
  DistributedCoupledSystem(DistributedFluid<FluidT>& fluid, Structure& structure, C coupling = C{},
                           contact::CoupledParams params = {})
      : fluid_(fluid), structure_(structure), coupling_(std::move(coupling)), params_(params) {
    params_.validate();
    coupling_.template accept_fluid<ContactNeighbourhood<FluidT>>();
    side_.load = VectorX::Zero(structure_.num_dofs());
    side_.f_prev = side_.load;
  }

  /// Every other end-of-step load on the structure (full dofs, N), the same on every
  /// rank (local). Throws `std::invalid_argument` on a wrong size.
  void set_structure_load(const VectorX& f) {
    require(f.size() == structure_.num_dofs(), "mpi::DistributedCoupledSystem", "load.size()",
            sphfem::detail::cat("equal num_dofs() = ", structure_.num_dofs()), f.size());
    side_.load = f;
  }
  /// The structure load set by `set_structure_load`, N (local).
  [[nodiscard]] const VectorX& structure_load() const { return side_.load; }

  /// Advances both domains by `dt` (s, > 0, the same on every rank) and reports the
  /// step, the same record on every rank (the penetration figures reduced over the
  /// ranks). Throws on every rank what `contact::CoupledSystem::step` throws, and
  /// `std::runtime_error` naming step and time when the structure's boundary moved
  /// more than one particle spacing during the step's contact passes.
  Record step(Scalar dt) {
    require(std::isfinite(static_cast<double>(dt)) && dt > Scalar(0), "mpi::DistributedCoupledSystem::step", "dt",
            "be finite and > 0", dt);
    const int k = params_.structure_substeps;
    contact::ExchangeRecord<Space> ex;
    fluid_.step(dt, [&](FluidT& local, Scalar dt_fluid) {
      try {
        side_.explicit_substeps(structure_, static_cast<double>(dt) / k, k);
        structure_.begin_step(static_cast<double>(dt) / k);
      } catch (const std::runtime_error& e) {
        sphfem::detail::rethrow_with_advice(e, dt);
      }
      // Every rank reaches the gather: a failure above is the same on every rank.
      const Scalar dx = local.spacing();
      const auto& cp = coupling_.params();
      const Scalar reach = Scalar(cp.contact_radius + cp.margin + cp.max_depth) * dx;
      const Box<Space> start = structure_box();
      Box<Space> region = start;
      region.lo.array() -= reach + 2 * dx;
      region.hi.array() += reach + 2 * dx;
      near_.gather(fluid_, region);
      try {
        ex = coupling_.exchange(near_, structure_, dt_fluid, side_.load);
      } catch (const std::runtime_error& e) {
        sphfem::detail::rethrow_with_advice(e, dt);
      }
      const Box<Space> end = structure_box();
      const Scalar moved = std::max((start.lo - end.lo).cwiseAbs().maxCoeff(), (start.hi - end.hi).cwiseAbs().maxCoeff());
      if (!(moved <= dx))
        run_failure("mpi::DistributedCoupledSystem", local.step_count(), local.time(),
                    sphfem::detail::cat("the structure's boundary moved ", moved, " m (more than the spacing dx = ", dx,
                                        " m) during the step's contact passes, beyond the particles gathered for "
                                        "them; use a smaller step"));
      give_back(local, region);
    });
    side_.commit(structure_, ex.nodal_force);
    coupling_.finish(fluid_.local(), structure_);
    const FluidT& local = fluid_.local();
    Record r = side_.template record<Space>(ex, local.step_count(), local.time(), dt);
    const auto [worst, inside] = check_(structure_, local.particles().x().leftCols(fluid_.owned()), local.spacing(),
                                        params_.check_depth);
    r.max_penetration = fluid_.max(worst);
    r.particles_inside = static_cast<Index>(fluid_.sum(static_cast<long long>(inside)));
    return r;
  }

  /// Writes or reads (`Ar::loading`, sphfem/io/checkpoint.hpp) what the driver carries
  /// between steps, as `contact::CoupledSystem::serialize` (local: each rank archives
  /// its copy, the same on every rank).
  template <class Ar>
  void serialize(Ar& ar) {
    side_.serialize(ar, coupling_, structure_.num_dofs());
  }

  /// Work of the coupling forces on the structure since the start, J (local; the same on every rank).
  [[nodiscard]] double transferred_energy() const { return side_.transferred; }
  /// The fluid.
  [[nodiscard]] DistributedFluid<FluidT>& fluid() { return fluid_; }
  /// The structure (this rank's copy).
  [[nodiscard]] Structure& structure() { return structure_; }
  /// The coupling policy (this rank's copy).
  [[nodiscard]] C& coupling() { return coupling_; }
  /// The driver parameters.
  [[nodiscard]] const contact::CoupledParams& params() const { return params_; }
  /// Particles in the last step's contact neighbourhood, all ranks together (local).
  [[nodiscard]] Index neighbourhood_size() const { return near_.particles().size(); }

 private:
  // The bounding box of the structure's nodes now, m.
  [[nodiscard]] Box<Space> structure_box() const {
    Box<Space> b{Vector::Constant(std::numeric_limits<Scalar>::infinity()),
                 Vector::Constant(-std::numeric_limits<Scalar>::infinity())};
    for (Index q = 0; q < structure_.num_nodes(); ++q) {
      const Vector x = structure_.node_position(q);
      b.lo = b.lo.cwiseMin(x);
      b.hi = b.hi.cwiseMax(x);
    }
    return b;
  }

  // The exchange's result on every local particle: a_ext as the exchange left it on
  // the neighbourhood (zero elsewhere, as the exchange zeroes it on every particle),
  // and the velocity, which a contact impulse changed. Owned particles and halo copies
  // alike: a copy has its owner's fields, so it is inside `region` exactly when its
  // owner is, and gets the same bits.
  void give_back(FluidT& local, const Box<Space>& region) {
    auto& pa = local.particles();
    auto a_ext = pa.a_ext();
    auto v = pa.v();
    const auto id = pa.id();
    const auto& np = near_.particles();
    for (Index i = 0; i < pa.size(); ++i) {
      if (!region.contains(pa.x().col(i))) {
        a_ext.col(i).setZero();
        continue;
      }
      const Index j = near_.find(id[i]);
      if (j < 0)
        throw std::logic_error(sphfem::detail::cat("sphfem::mpi::DistributedCoupledSystem: particle ", id[i],
                                                   " lies in the contact region but was not gathered"));
      a_ext.col(i) = np.a_ext().col(j);
      v.col(i) = np.v().col(j);
    }
  }

  DistributedFluid<FluidT>& fluid_;
  Structure& structure_;
  C coupling_;
  contact::CoupledParams params_;
  sphfem::detail::StructureSide<VectorX> side_;
  sphfem::detail::PenetrationCheck<Space> check_;
  ContactNeighbourhood<FluidT> near_;
};

}  // namespace sphfem::mpi
