#pragma once
/// \file
/// The coupling policy family. A coupling exchanges forces between a fluid and a
/// structure inside one fluid step: `exchange(fluid, structure, dt, load)` runs in
/// the fluid's step hook (fluid accelerations `a` known at the current
/// configuration, nothing moved yet) after `structure.begin_step(dt)`; it must
/// leave the fluid's `a_ext` set for the whole step (or, where the fluid's integrator
/// allows it, a velocity change given before the drift) and the structure solved for
/// the end of the step under `load` plus the coupling's nodal forces, and report
/// what it did. The driver (`CoupledSystem`, coupled.hpp) commits the structure
/// after the fluid moved. Models: `ContactMechanics` (the paper, §3). The seam for
/// a second model (boundary particles on the FE surface with a pressure integral)
/// is described in docs/coupling.md.
///
/// The two sides of the seam are concepts too: `CoupledFluid` (`sph::Fluid` with
/// any policies) and `CoupledStructure` (`fem::Solver` with any element, integrator
/// and damping) list exactly what `CoupledSystem` and `ContactMechanics` call.

#include <concepts>
#include <cstddef>
#include <string_view>

#include <Eigen/Core>

#include <sphfem/core/space.hpp>
#include <sphfem/sph/integrator.hpp>

namespace sphfem::contact {

/// What one exchange did (forces in N; 2-D: N per m of depth).
template <SpaceLike S>
struct ExchangeRecord {
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> nodal_force;  ///< coupling force on the structure, full dofs, N
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> displacement;  ///< structure displacement u(t+Δt) the exchange left, m
  Vector force_on_fluid = Vector::Zero();       ///< Σ over particles of the contact force (m a_ext, or impulse / Δt), N
  Vector force_on_structure = Vector::Zero();   ///< Σ over nodes of the nodal force, N
  Index contacts = 0;        ///< contacts carrying force (λ > 0)
  Index candidates = 0;      ///< candidate contacts of the last pass
  int passes = 0;            ///< contact solves (each followed by a structure solve)
  int solver_iterations = 0; ///< active-set iterations over all passes
  bool converged = false;    ///< predicted end-of-step gaps within tolerance and every solve converged
  Scalar predicted_min_gap = 0;  ///< smallest predicted end-of-step gap g after the last pass, m (0 if no contact)
};

/// What a contact exchange reads and writes of a fluid: a space, a fluid integrator
/// whose `kicks_in_hook` and `name` the coupling reads, the spacing dx (m),
/// `predicted_position(i, dt)` (m), and the particles' size, x, v, a_ext, m and id.
/// `sph::Fluid` models it, and so does a stand-in that holds only the particles near
/// a structure (`mpi::ContactNeighbourhood`, sphfem/mpi/distributed_coupled.hpp).
template <class F>
concept ContactFluid = sph::FluidIntegrator<typename F::IntegratorType> &&
    requires(F& f, const F& cf, typename F::Scalar dt, Index i) {
      typename F::Space;
      { cf.spacing() } -> std::convertible_to<typename F::Scalar>;
      { cf.predicted_position(i, dt) } -> std::convertible_to<typename F::Space::Vector>;
      { f.particles().size() } -> std::convertible_to<Index>;
      f.particles().x();
      f.particles().v();
      f.particles().a_ext();
      f.particles().m();
      f.particles().id();
    };

/// The fluid side of the seam: a `ContactFluid` that also steps: `step(dt, hook)`
/// (the hook runs before anything moves, with the accelerations of the current
/// configuration; `CoupledSystem` passes a lambda, the check a function pointer) and
/// the step count and time after a step.
template <class F>
concept CoupledFluid = ContactFluid<F> &&
    requires(F& f, const F& cf, typename F::Scalar dt, void (*hook)(F&, typename F::Scalar)) {
      f.step(dt, hook);
      { cf.step_count() } -> std::convertible_to<long long>;
      { cf.time() } -> std::convertible_to<double>;
    };

/// The structure side of the seam: the step `begin_step(dt)` (s) → `solve_step(f)`
/// (repeatable; the end-of-step displacement, m) → `commit()`, the end-of-step
/// `compliance(df)` (m per N; `StructureCompliance` also uses `compliance_columns`
/// and `compliance_block` where the structure has them), the committed displacement
/// and velocity, the dof and node counts, `node_position(n)` (m) and the boundary:
/// `boundary_segments()` (2-D, node indices `a`, `b`) or `boundary_faces()` (3-D,
/// four `nodes` each). Vectors are full dof vectors `VectorX`.
template <class St>
concept CoupledStructure = requires(St& s, const St& cs, double dt, Index n, const typename St::VectorX& f) {
  { cs.num_dofs() } -> std::convertible_to<Index>;
  { cs.num_nodes() } -> std::convertible_to<Index>;
  s.begin_step(dt);
  { s.solve_step(f) } -> std::convertible_to<typename St::VectorX>;
  s.commit();
  { cs.compliance(f) } -> std::convertible_to<typename St::VectorX>;
  { cs.displacement() } -> std::convertible_to<typename St::VectorX>;
  { cs.velocity() } -> std::convertible_to<typename St::VectorX>;
  { cs.node_position(n) } -> std::convertible_to<typename St::Vector>;
} && (requires(const St& cs) {
  { cs.boundary_segments().size() } -> std::convertible_to<std::size_t>;
  { cs.boundary_segments()[0].a } -> std::convertible_to<Index>;
  { cs.boundary_segments()[0].b } -> std::convertible_to<Index>;
} || requires(const St& cs) {
  { cs.boundary_faces().size() } -> std::convertible_to<std::size_t>;
  { cs.boundary_faces()[0].nodes[0] } -> std::convertible_to<Index>;
});

/// A coupling policy for fluid `F` and structure `St` (see the file comment):
/// `accept_fluid<F>()` refuses (std::invalid_argument) a fluid it cannot couple,
/// before any step; `exchange` runs in the step hook; `finish(f, s)` runs after the
/// fluid moved and the structure committed.
template <class C, class F, class St>
concept Coupling = requires(C& c, const C& cc, F& f, St& s, typename F::Scalar dt,
                            const Eigen::Matrix<typename F::Scalar, Eigen::Dynamic, 1>& load) {
  { C::name } -> std::convertible_to<std::string_view>;
  cc.template accept_fluid<F>();
  { c.exchange(f, s, dt, load) } -> std::same_as<ExchangeRecord<typename F::Space>>;
  c.finish(f, s);
};

}  // namespace sphfem::contact
