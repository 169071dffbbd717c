#pragma once
/// \file
/// Fluid time integrators. An integrator advances the particles over one step
/// through the operations a fluid offers (`Ops`: `particles()`, `xsph(i)`,
/// `positions_moved()`), and permutes any per-particle state it keeps when the fluid
/// reorders its particles. Both models here use one force evaluation per step, at the
/// end of the step, so the accelerations at the current configuration are known
/// when the next step begins (the coupling seam of `Fluid::step`). Each declares
/// what the guards and the coupling need to know of it: `viscous_guard` (the factor
/// on the viscosity's step limit, `sph::viscous_step`) and `kicks_in_hook` (whether a
/// velocity change made in the step hook carries into the drift, which
/// `contact::ContactKick::before_drift` needs), and `stateless` (whether it keeps
/// nothing per particle between steps, so that the particle set may be replaced
/// between steps: `Fluid::replace_particles`, the domain decomposition of
/// sphfem/mpi/distributed_fluid.hpp).

#include <concepts>
#include <span>
#include <string_view>
#include <vector>

#include <sphfem/core/error.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::sph {

namespace detail {
/// Stands for the operations a fluid hands its integrator's `advance` (`particles()`,
/// `xsph(i)`, `positions_moved(density_dt = 0)`; `Fluid::StepOps`) in the
/// `FluidIntegrator` check. `advance` is a member template, so the check sees only
/// its declaration.
struct StepOpsArchetype {};
}  // namespace detail

/// A fluid time integrator: a name, its declared facts (`kicks_in_hook`,
/// `viscous_guard`, `stateless`), parameter validation, `advance(ops, dt)` (one step) and a
/// permutation hook for the per-particle state it keeps.
template <class I>
concept FluidIntegrator = requires(I& i, const I& ci, std::span<const Index> order, detail::StepOpsArchetype& ops,
                                   double dt) {
  { I::name } -> std::convertible_to<std::string_view>;
  { I::kicks_in_hook } -> std::convertible_to<bool>;
  { I::viscous_guard } -> std::convertible_to<double>;
  { I::stateless } -> std::convertible_to<bool>;
  ci.validate();
  i.advance(ops, dt);
  i.permute(order);
};

/// Leap-frog kick-drift-kick, second order in x and v, symplectic:
/// `v += dt/2 (a + a_ext)`, `x += dt (v + δv_xsph)`, then at the new positions
/// `ρ += dt dρ/dt(x, v)` (the density is advanced with the drift velocity, between
/// the two passes of the force evaluation), forces, and `v += dt/2 (a + a_ext)`.
/// Advancing ρ in the kicks instead (with lagged rates) pairs ρ and v like forward
/// Euler and lets acoustic modes grow; in the drift they pair like symplectic Euler.
struct LeapFrog {
  static constexpr std::string_view name = "leap-frog (kick-drift-kick)";
  /// A velocity change made in the step hook acts as an impulse before the drift: it
  /// moves the particle by dt·Δv and stays in the end-of-step velocity (the contact
  /// coupling's `ContactKick::before_drift` relies on it).
  static constexpr bool kicks_in_hook = true;
  /// The viscous step limit holds as the viscosity states it (measured edge > h/(α c₀),
  /// docs/stability.md).
  static constexpr double viscous_guard = 1.0;
  /// Each step starts from the particles' fields alone.
  static constexpr bool stateless = true;
  /// Nothing to check.
  void validate() const {}
  /// No per-particle state.
  void permute(std::span<const Index>) {}

  /// One step of length `dt`; `a_ext` acts on both half kicks.
  template <class Ops, class Scalar>
  void advance(Ops& ops, Scalar dt) {
    auto& pa = ops.particles();
    const Index n = pa.size();
    const Scalar half = dt / 2;
    {
      auto x = pa.x();
      auto v = pa.v();
      const auto a = pa.a();
      const auto a_ext = pa.a_ext();
      SPHFEM_OMP_FOR
      for (Index i = 0; i < n; ++i) {
        v.col(i) += half * (a.col(i) + a_ext.col(i));
        x.col(i) += dt * (v.col(i) + ops.xsph(i));
      }
    }
    ops.positions_moved(dt);
    auto v = pa.v();
    const auto a = pa.a();
    const auto a_ext = pa.a_ext();
    SPHFEM_OMP_FOR
    for (Index i = 0; i < n; ++i) v.col(i) += half * (a.col(i) + a_ext.col(i));
  }
};

/// Verlet (the DualSPHysics scheme): `x += dt (v + δv_xsph) + dt²/2 (a + a_ext)`,
/// `v⁺ = v⁻ + 2dt (a + a_ext)`, `ρ⁺ = ρ⁻ + 2dt dρ/dt`, with a first-order (Euler) step
/// every `euler_every` steps to bind the odd and even sequences. Keeps `v⁻`, `ρ⁻`.
template <SpaceLike S>
struct Verlet {
  using Scalar = typename S::Scalar;
  static constexpr std::string_view name = "Verlet (Euler every N steps)";
  /// The two-step velocity update starts from the previous step's velocity, so it
  /// drops a velocity change made in the step hook.
  static constexpr bool kicks_in_hook = false;
  /// The two-step update v⁺ = v⁻ + 2Δt a amplifies a velocity-proportional force
  /// (|λ| = γΔt + √(1 + γ²Δt²) > 1) between its Euler steps: its measured edge is
  /// 0.06-0.16 h/(α c₀) against leap-frog's > h/(α c₀) (docs/stability.md), so its
  /// viscous limit carries the factor 0.1 (below every measured Verlet edge at α >= 1:
  /// 0.06-0.19 at α = 1, down to 0.016-0.031 at α = 3).
  static constexpr double viscous_guard = 0.1;
  /// It keeps `v⁻`, `ρ⁻` per particle between steps.
  static constexpr bool stateless = false;
  int euler_every = 40;  ///< Euler step period (>= 1)

  /// Throws `std::invalid_argument` unless euler_every >= 1.
  void validate() const { require(euler_every >= 1, "sph::Verlet", "euler_every", "be >= 1", euler_every); }
  /// Follows the fluid's reorder.
  void permute(std::span<const Index> order) {
    if (static_cast<std::size_t>(rho_old_.size()) != order.size()) return;
    std::vector<Scalar> v(v_old_.size()), r(rho_old_.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
      const std::size_t s = static_cast<std::size_t>(order[k]);
      r[k] = rho_old_[s];
      for (int c = 0; c < S::dim; ++c) v[k * S::dim + c] = v_old_[s * S::dim + c];
    }
    v_old_.swap(v);
    rho_old_.swap(r);
  }

  /// Writes or reads (`Ar::loading`) the step count and `v⁻`, `ρ⁻`: the state a
  /// restart needs to continue the same odd/even sequence (sphfem/io/checkpoint.hpp).
  template <class Ar>
  void serialize(Ar& ar) {
    ar(count_, v_old_, rho_old_);
  }

  /// One step of length `dt`.
  template <class Ops>
  void advance(Ops& ops, Scalar dt) {
    auto& pa = ops.particles();
    const Index n = pa.size();
    const bool euler = count_ % euler_every == 0 || static_cast<Index>(rho_old_.size()) != n;
    v_old_.resize(static_cast<std::size_t>(n * S::dim));
    rho_old_.resize(static_cast<std::size_t>(n));
    auto x = pa.x();
    auto v = pa.v();
    const auto a = pa.a();
    const auto a_ext = pa.a_ext();
    auto rho = pa.rho();
    const auto drho = pa.drho();
    Eigen::Map<Eigen::Matrix<Scalar, S::dim, Eigen::Dynamic>> v_old(v_old_.data(), S::dim, n);
    Eigen::Map<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> rho_old(rho_old_.data(), n);
    SPHFEM_OMP_FOR
    for (Index i = 0; i < n; ++i) {
      const typename S::Vector acc = a.col(i) + a_ext.col(i);
      const typename S::Vector vn = v.col(i);
      const Scalar rn = rho[i];
      x.col(i) += dt * (vn + ops.xsph(i)) + (dt * dt / 2) * acc;
      if (euler) {
        v.col(i) = vn + dt * acc;
        rho[i] = rn + dt * drho[i];
      } else {
        v.col(i) = v_old.col(i) + (2 * dt) * acc;
        rho[i] = rho_old[i] + (2 * dt) * drho[i];
      }
      v_old.col(i) = vn;
      rho_old[i] = rn;
    }
    ++count_;
    ops.positions_moved();
  }

 private:
  long long count_ = 0;
  std::vector<Scalar> v_old_, rho_old_;
};

}  // namespace sphfem::sph
