#pragma once
/// \file
/// The weakly compressible SPH fluid (paper §2.1, METHOD.md §1): one fused,
/// gathering pair loop for density rate, acceleration and XSPH; mirror-particle
/// walls; a time integrator policy; the coupling seam (`a_ext`, the step hook,
/// `predicted_position`).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <sphfem/core/box.hpp>
#include <sphfem/core/error.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/sph/cell_list.hpp>
#include <sphfem/sph/diffusion.hpp>
#include <sphfem/sph/eos.hpp>
#include <sphfem/sph/eos/tait.hpp>
#include <sphfem/sph/integrator.hpp>
#include <sphfem/sph/kernel.hpp>
#include <sphfem/sph/kernels/cubic_spline.hpp>
#include <sphfem/sph/particles.hpp>
#include <sphfem/sph/viscosity.hpp>
#include <sphfem/sph/walls.hpp>
#include <sphfem/sph/xsph.hpp>

namespace sphfem::sph {

/// Scene parameters of a fluid (SI units).
template <SpaceLike S>
struct FluidParams {
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  Scalar h = 0;                       ///< smoothing length, m (> 0; paper: 1.33 dx)
  Scalar dx = 0;                      ///< initial particle spacing, m (> 0)
  Vector gravity = Vector::Zero();    ///< gravity, m/s² (finite; e.g. (0, -9.81))
  Tank<S> tank;                       ///< the tank; every particle must start inside it
  Scalar cfl = Scalar(0.25);          ///< Courant number C_CFL of `stable_dt` (0 < C <= 1)
  int reorder_every = 1;              ///< reorder particles by cell every this many steps (>= 1)
};

/// A step hook that does nothing (compiles away).
struct NoHook {
  template <class F, class T>
  void operator()(F&, T) const noexcept {}
};

/// A weakly compressible SPH fluid in a tank with free-slip mirror walls.
///
/// Policies (all checked by concepts; defaults are the paper's choice):
/// `K` kernel, `E` equation of state, `V` artificial viscosity, `X` XSPH,
/// `Dd` density diffusion, `I` time integrator. "No" policies compile no code.
///
/// Accelerations `a` always belong to the current configuration: they are computed
/// at construction and at the end of every step.
template <SpaceLike S, Kernel K = CubicSpline<S>, EquationOfState E = Tait, ArtificialViscosity V = Monaghan,
          XsphPolicy X = XSPH, DensityDiffusion Dd = NoDiffusion, FluidIntegrator I = LeapFrog>
class Fluid {
  static_assert(std::is_same_v<typename K::Space, S>, "sphfem::sph::Fluid: the kernel's Space must be the fluid's Space");

 public:
  using Space = S;
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  using IVector = typename S::IVector;
  static constexpr int dim = S::dim;
  using KernelType = K;
  using EosType = E;
  using ViscosityType = V;
  using XsphType = X;
  using DiffusionType = Dd;
  using IntegratorType = I;

  /// The policy values, stored at zero cost for empty ones.
  struct Models {
    [[no_unique_address]] K kernel;
    E eos;
    [[no_unique_address]] V viscosity;
    [[no_unique_address]] X xsph;
    [[no_unique_address]] Dd diffusion;
    [[no_unique_address]] I integrator;
  };

  /// Takes the particles (moved in) and validates everything before any work:
  /// throws `std::invalid_argument` for h, dx <= 0, a bad CFL number or gravity, a bad
  /// policy parameter, no particles, a particle outside the tank, or a particle with
  /// non-positive density or mass. Then reorders the particles by cell and computes
  /// the accelerations of the initial state (`p` from the EOS).
  Fluid(Particles<S> particles, const FluidParams<S>& params, E eos, V viscosity = {}, X xsph = {},
        Dd diffusion = {}, K kernel = {}, I integrator = {})
      : particles_(std::move(particles)),
        params_(params),
        models_{kernel, eos, viscosity, xsph, diffusion, integrator},
        cells_(validated_grid(params)) {
    validate();
    setup_constants();
    const Index n = particles_.size();
    auto p = particles_.p();
    const auto rho = particles_.rho();
    for (Index i = 0; i < n; ++i) p[i] = models_.eos.pressure(rho[i]);
    reorder();
    evaluate();
    finish();
  }

  // ---- the coupling seam ---------------------------------------------------------

  /// The particles (fields as Eigen maps; `a_ext` is for the user or the coupling).
  [[nodiscard]] Particles<S>& particles() { return particles_; }
  [[nodiscard]] const Particles<S>& particles() const { return particles_; }

  /// Advances by `dt` (> 0, s). `hook(*this, dt)` runs first, when `a` of the current
  /// configuration is known and before anything moves; what it writes into `a_ext`
  /// acts as a constant extra acceleration over the whole step. Particles are
  /// reordered only after they moved, never between the hook and the update.
  /// Throws `std::invalid_argument` for a bad dt and `std::runtime_error` naming the
  /// step, time and particle id when the state goes non-finite or a density <= 0.
  template <class Hook = NoHook>
  void step(Scalar dt, Hook&& hook = {}) {
    require(std::isfinite(static_cast<double>(dt)) && dt > Scalar(0), "sph::Fluid::step", "dt", "be finite and > 0", dt);
    hook(*this, dt);
    StepOps ops{*this};
    models_.integrator.advance(ops, dt);
    time_ += static_cast<double>(dt);
    ++step_;
    finish();
  }

  /// Advances by `stable_dt()` (optionally capped by `max_dt`); returns the step used.
  template <class Hook = NoHook>
  Scalar step_adaptive(Hook&& hook = {}, Scalar max_dt = std::numeric_limits<Scalar>::infinity()) {
    const Scalar dt = std::min(stable_dt(), max_dt);
    step(dt, std::forward<Hook>(hook));
    return dt;
  }

  /// Where particle i will be at the end of a step of length `dt` given the current
  /// `a + a_ext` (and the XSPH correction): `x + dt (v + dt/2 (a + a_ext)) + dt δv_xsph`.
  /// Exact for both integrators here.
  [[nodiscard]] Vector predicted_position(Index i, Scalar dt) const {
    const Vector acc = particles_.a().col(i) + particles_.a_ext().col(i);
    return particles_.x().col(i) + dt * (particles_.v().col(i) + (dt / 2) * acc) + dt * xsph(i);
  }

  /// XSPH velocity correction δv_i of the current configuration (zero without XSPH), m/s.
  [[nodiscard]] Vector xsph(Index i) const {
    if constexpr (X::enabled) return Eigen::Map<const Vector>(xsph_.data() + static_cast<std::size_t>(i) * dim);
    else return Vector::Zero();
  }

  /// CFL/force-limited step `C_CFL · min(h/(c₀ + max|v|), √(h/max|a + a_ext|))`, s.
  [[nodiscard]] Scalar stable_dt() const {
    const Scalar h = params_.h;
    Scalar dt = h / (c0_ + std::sqrt(max_v2_));
    if (max_a2_ > Scalar(0)) dt = std::min(dt, std::sqrt(h / std::sqrt(max_a2_)));
    return params_.cfl * dt;
  }

  // ---- accessors -------------------------------------------------------------------

  /// Simulated time, s.
  [[nodiscard]] double time() const { return time_; }
  /// Steps taken.
  [[nodiscard]] long long step_count() const { return step_; }
  /// Initial particle spacing dx, m.
  [[nodiscard]] Scalar spacing() const { return params_.dx; }
  /// Smoothing length h, m.
  [[nodiscard]] Scalar smoothing_length() const { return params_.h; }
  /// Support radius κh, m.
  [[nodiscard]] Scalar support() const { return radius_; }
  /// Gravity, m/s².
  [[nodiscard]] const Vector& gravity() const { return params_.gravity; }
  /// The tank.
  [[nodiscard]] const Tank<S>& tank() const { return params_.tank; }
  /// The scene parameters.
  [[nodiscard]] const FluidParams<S>& params() const { return params_; }
  /// The policy values.
  [[nodiscard]] const Models& models() const { return models_; }
  /// The kernel.
  [[nodiscard]] const K& kernel() const { return models_.kernel; }
  /// The equation of state.
  [[nodiscard]] const E& eos() const { return models_.eos; }
  /// Mirror particles of the last force evaluation.
  [[nodiscard]] Index ghost_count() const { return ghosts_.size(); }
  /// Largest speed |v| at the end of the last step, m/s.
  [[nodiscard]] Scalar max_speed() const { return std::sqrt(max_v2_); }
  /// Total fluid mass, kg.
  [[nodiscard]] double total_mass() const { return particles_.m().template cast<double>().sum(); }

 private:
  /// What an integrator may do to the fluid during `advance`.
  struct StepOps {
    Fluid& f;
    Particles<S>& particles() { return f.particles_; }
    Vector xsph(Index i) const { return f.xsph(i); }
    /// After a drift: walls, reorder, neighbours, `dρ/dt` at the new positions, then
    /// `ρ += density_dt · dρ/dt` (when > 0) before the forces are computed.
    void positions_moved(Scalar density_dt = 0) {
      reflect_into_tank(f.params_.tank, f.particles_);
      if (++f.since_reorder_ >= f.params_.reorder_every) f.reorder();
      f.evaluate(density_dt);
    }
  };

  static CellList<S> validated_grid(const FluidParams<S>& params) {
    require_positive(params.h, "sph::Fluid", "h");
    params.tank.validate();
    const Scalar r = static_cast<Scalar>(K::support) * params.h;
    Box<S> grid{params.tank.box.lo - Vector::Constant(r), params.tank.box.hi + Vector::Constant(r)};
    return CellList<S>(grid, r);
  }

  void validate() const {
    const char* where = "sph::Fluid";
    require_positive(params_.h, where, "h");
    require_positive(params_.dx, where, "dx");
    require(std::isfinite(static_cast<double>(params_.cfl)) && params_.cfl > Scalar(0) && params_.cfl <= Scalar(1), where,
            "cfl", "lie in (0, 1]", params_.cfl);
    require(params_.gravity.allFinite(), where, "gravity", "be finite", params_.gravity.transpose());
    require(params_.reorder_every >= 1, where, "reorder_every", "be >= 1", params_.reorder_every);
    models_.eos.validate();
    models_.viscosity.validate();
    models_.xsph.validate();
    models_.diffusion.validate();
    models_.integrator.validate();
    const Index n = particles_.size();
    require(n > 0, where, "particles", "be non-empty (an empty scene)", n);
    const auto x = particles_.x();
    const auto v = particles_.v();
    const auto rho = particles_.rho();
    const auto m = particles_.m();
    for (Index i = 0; i < n; ++i) {
      const Vector xi = x.col(i);
      if (!xi.allFinite() || !params_.tank.box.contains(xi))
        invalid(where, sphfem::detail::cat("position of particle ", i), "lie inside the tank", xi.transpose());
      require(v.col(i).allFinite(), where, sphfem::detail::cat("velocity of particle ", i), "be finite", v.col(i).transpose());
      require_positive(rho[i], where, sphfem::detail::cat("density of particle ", i));
      require_positive(m[i], where, sphfem::detail::cat("mass of particle ", i));
    }
  }

  void setup_constants() {
    const Scalar h = params_.h;
    radius_ = static_cast<Scalar>(K::support) * h;
    radius2_ = radius_ * radius_;
    c0_ = static_cast<Scalar>(models_.eos.c0);
    if constexpr (V::enabled) {
      alpha_half_ = static_cast<Scalar>(models_.viscosity.alpha) / 2;
      beta_ = static_cast<Scalar>(models_.viscosity.beta);
      eta2_ = static_cast<Scalar>(models_.viscosity.eta2_factor) * h * h;
    } else {
      eta2_ = Scalar(0.001) * h * h;
    }
    if constexpr (X::enabled) xsph_eps2_ = static_cast<Scalar>(models_.xsph.eps) * 2;
    if constexpr (Dd::enabled) diff_coef_ = Scalar(2) * static_cast<Scalar>(models_.diffusion.delta) * h * c0_;
  }

  /// Sorts the fluid particles by cell (every field, and the integrator's state).
  void reorder() {
    since_reorder_ = 0;
    const auto x = particles_.x();
    cells_.build(x);
    particles_.reorder(cells_.order());
    models_.integrator.permute(cells_.order());
  }

  /// Ghosts, cell list over fluid + ghosts, packed neighbour arrays, then the two
  /// gathering passes: density rate; optionally `ρ += density_dt · dρ/dt`; forces.
  void evaluate(Scalar density_dt = 0) {
    const Index n = particles_.size();
    ghosts_.generate(params_.tank, particles_, radius_);
    const Index g = ghosts_.size();
    const Index total = n + g;
    const auto x = particles_.x();
    const auto v = particles_.v();
    const auto rho = particles_.rho();
    const auto m = particles_.m();
    cells_.build(total, [&](Index k) -> Vector { return k < n ? Vector(x.col(k)) : ghosts_.position(k - n); });

    // Per-particle quantities the pair loop reads: P/ρ², c (computed once per particle).
    pr2_.resize(static_cast<std::size_t>(n));
    cs_.resize(static_cast<std::size_t>(n));
    SPHFEM_OMP_FOR
    for (Index i = 0; i < n; ++i) {
      const Scalar r = rho[i];
      pr2_[static_cast<std::size_t>(i)] = models_.eos.pressure(r) / (r * r);
      cs_[static_cast<std::size_t>(i)] = models_.eos.sound_speed(r);
    }

    // Packed neighbour data in cell order (fluid and ghosts together), one array per
    // component so the distance pass streams through memory.
    for (int k = 0; k < dim; ++k) {
      nx_[k].resize(static_cast<std::size_t>(total));
      nv_[k].resize(static_cast<std::size_t>(total));
    }
    nrho_.resize(static_cast<std::size_t>(total));
    npr2_.resize(static_cast<std::size_t>(total));
    nc_.resize(static_cast<std::size_t>(total));
    nm_.resize(static_cast<std::size_t>(total));
    packed_of_.resize(static_cast<std::size_t>(n));
    nsrc_.resize(static_cast<std::size_t>(total));
    const auto order = cells_.order();
    SPHFEM_OMP_FOR
    for (Index s = 0; s < total; ++s) {
      const std::size_t us = static_cast<std::size_t>(s);
      const Index k = order[us];
      Index src = k;
      Vector xs, vs;
      if (k < n) {
        xs = x.col(k);
        vs = v.col(k);
        packed_of_[static_cast<std::size_t>(k)] = s;
      } else {
        src = ghosts_.source(k - n);
        xs = ghosts_.position(k - n);
        vs = MirrorGhosts<S>::reflect_velocity(v.col(src), ghosts_.mask(k - n));
      }
      for (int c = 0; c < dim; ++c) {
        nx_[c][us] = xs[c];
        nv_[c][us] = vs[c];
      }
      const std::size_t u = static_cast<std::size_t>(src);
      nsrc_[us] = src;
      nrho_[us] = rho[src];
      npr2_[us] = pr2_[u];
      nc_[us] = cs_[u];
      nm_[us] = m[src];
    }
    density_pass();
    if (density_dt > Scalar(0)) {
      auto rho_w = particles_.rho();
      const auto drho = particles_.drho();
      SPHFEM_OMP_FOR
      for (Index i = 0; i < n; ++i) rho_w[i] += density_dt * drho[i];
      refresh_packed_density();
    }
    force_pass();
  }

  /// Neighbour-list capacity per particle: four times the particles a support ball
  /// holds at the initial spacing (grown on demand).
  [[nodiscard]] Index initial_capacity() const {
    const double k = static_cast<double>(radius_ / params_.dx);
    const double ball = S::dim == 2 ? 3.14159265358979 * k * k : 4.18879020478639 * k * k * k;
    return static_cast<Index>(4 * ball) + 16;
  }

  /// Pass 1 at the new positions: neighbour lists (a branch-free distance pass
  /// compacts the 3^D-cell candidates inside the support) and the density rate
  /// `dρ/dt` (continuity, plus δ-SPH diffusion).
  void density_pass() {
    const Index n = particles_.size();
    auto drho = particles_.drho();
    if (cap_ == 0) cap_ = initial_capacity();
    const Scalar h = params_.h;
    const Scalar r2max = radius2_;
    const K kernel = models_.kernel;
    const Scalar eta2 = eta2_;
    std::array<const Scalar*, dim> px, pv;
    for (int k = 0; k < dim; ++k) px[k] = nx_[k].data(), pv[k] = nv_[k].data();
    const Scalar* __restrict prho = nrho_.data();
    const Scalar* __restrict pm = nm_.data();
    for (;;) {
      nb_.resize(static_cast<std::size_t>(n * cap_));
      nb_r2_.resize(static_cast<std::size_t>(n * cap_));
      nb_count_.resize(static_cast<std::size_t>(n));
      Index overflow = 0;
      SPHFEM_PRAGMA(omp parallel for schedule(static) reduction(max : overflow))
      for (Index i = 0; i < n; ++i) {
        const std::size_t si = static_cast<std::size_t>(packed_of_[static_cast<std::size_t>(i)]);
        Vector xi, vi;
        for (int k = 0; k < dim; ++k) xi[k] = px[k][si], vi[k] = pv[k][si];
        const Scalar rho_i = prho[si];
        std::int32_t* __restrict bi = nb_.data() + static_cast<std::size_t>(i * cap_);
        Scalar* __restrict br = nb_r2_.data() + static_cast<std::size_t>(i * cap_);
        Index count = 0;
        const IVector c = cells_.cell_coords(xi);
        cells_.for_each_range(c - IVector::Ones(), c + IVector::Ones(), [&](Index b, Index e) {
          for (Index s = b; s < e; ++s) {
            Scalar r2 = 0;
            for (int k = 0; k < dim; ++k) {
              const Scalar d = xi[k] - px[k][s];
              r2 += d * d;
            }
            const bool inside = (r2 < r2max) & (r2 > Scalar(0));
            if (count < cap_) {
              bi[count] = static_cast<std::int32_t>(s);
              br[count] = r2;
            }
            count += inside;
          }
        });
        nb_count_[static_cast<std::size_t>(i)] = count;
        if (count > cap_) {
          overflow = std::max(overflow, count);
          continue;
        }
        Scalar dr = 0, diff = 0;
        for (Index t = 0; t < count; ++t) {
          const std::size_t s = static_cast<std::size_t>(bi[t]);
          const Scalar r2 = br[t];
          Vector x_ij, v_ij;
          for (int k = 0; k < dim; ++k) x_ij[k] = xi[k] - px[k][s], v_ij[k] = vi[k] - pv[k][s];
          const Scalar r = std::sqrt(r2);
          const Scalar f = kernel.derivative(r, h) / r;  // ∇_i W_ij = f x_ij
          dr += pm[s] * f * v_ij.dot(x_ij);
          if constexpr (Dd::enabled) diff += (prho[s] - rho_i) * (-f * r2) / (r2 + eta2) * pm[s] / prho[s];
        }
        if constexpr (Dd::enabled) dr += diff_coef_ * diff;
        drho[i] = dr;
      }
      if (overflow == 0) break;
      cap_ = 2 * overflow;  // a rare compression: grow the lists and redo the pass
    }
  }

  /// Refreshes the packed ρ, P/ρ², c after the densities changed between the passes.
  void refresh_packed_density() {
    const Index n = particles_.size();
    const auto rho = particles_.rho();
    SPHFEM_OMP_FOR
    for (Index i = 0; i < n; ++i) {
      const Scalar r = rho[i];
      pr2_[static_cast<std::size_t>(i)] = models_.eos.pressure(r) / (r * r);
      cs_[static_cast<std::size_t>(i)] = models_.eos.sound_speed(r);
    }
    const Index total = static_cast<Index>(nsrc_.size());
    SPHFEM_OMP_FOR
    for (Index s = 0; s < total; ++s) {
      const std::size_t us = static_cast<std::size_t>(s);
      const Index src = nsrc_[us];
      nrho_[us] = rho[src];
      npr2_[us] = pr2_[static_cast<std::size_t>(src)];
      nc_[us] = cs_[static_cast<std::size_t>(src)];
    }
  }

  /// Pass 2 over the stored neighbour lists: acceleration (pressure, viscosity,
  /// gravity) and the XSPH correction. Each particle gathers over its own list.
  void force_pass() {
    const Index n = particles_.size();
    auto a = particles_.a();
    if constexpr (X::enabled) xsph_.resize(static_cast<std::size_t>(n * dim));
    const Scalar h = params_.h;
    const Vector gvec = params_.gravity;
    const K kernel = models_.kernel;
    const Scalar eta2 = eta2_, alpha_half = alpha_half_, beta = beta_;
    std::array<const Scalar*, dim> px, pv;
    for (int k = 0; k < dim; ++k) px[k] = nx_[k].data(), pv[k] = nv_[k].data();
    const Scalar* __restrict prho = nrho_.data();
    const Scalar* __restrict ppr2 = npr2_.data();
    const Scalar* __restrict pc = nc_.data();
    const Scalar* __restrict pm = nm_.data();
    SPHFEM_OMP_FOR
    for (Index i = 0; i < n; ++i) {
      const std::size_t si = static_cast<std::size_t>(packed_of_[static_cast<std::size_t>(i)]);
      Vector xi, vi;
      for (int k = 0; k < dim; ++k) xi[k] = px[k][si], vi[k] = pv[k][si];
      const Scalar rho_i = prho[si], pr2_i = ppr2[si], c_i = pc[si];
      const std::int32_t* __restrict bi = nb_.data() + static_cast<std::size_t>(i * cap_);
      const Scalar* __restrict br = nb_r2_.data() + static_cast<std::size_t>(i * cap_);
      const Index count = nb_count_[static_cast<std::size_t>(i)];
      Vector acc = Vector::Zero();
      Vector xs = Vector::Zero();
      for (Index t = 0; t < count; ++t) {
        const std::size_t s = static_cast<std::size_t>(bi[t]);
        const Scalar r2 = br[t];
        Vector x_ij, v_ij;
        for (int k = 0; k < dim; ++k) x_ij[k] = xi[k] - px[k][s], v_ij[k] = vi[k] - pv[k][s];
        const Scalar r = std::sqrt(r2);
        const Scalar m_j = pm[s];
        const Scalar rho_sum = rho_i + prho[s];
        // One division for 1/r, 1/(ρ_i+ρ_j) and 1/(r²+η²).
        const Scalar e2 = r2 + eta2;
        const Scalar inv = Scalar(1) / (r * rho_sum * e2);
        const Scalar f = kernel.derivative(r, h) * (inv * rho_sum * e2);  // ∇_i W_ij = f x_ij
        Scalar pij = pr2_i + ppr2[s];
        if constexpr (V::enabled) {
          // Only approaching pairs (v_ij·x_ij < 0) feel the viscosity: μ = 0 otherwise.
          const Scalar mu = h * std::min(v_ij.dot(x_ij), Scalar(0)) * (inv * r * rho_sum);
          pij += (-alpha_half * (c_i + pc[s]) * mu + beta * mu * mu) * Scalar(2) * (inv * r * e2);
        }
        acc -= (m_j * pij * f) * x_ij;
        if constexpr (X::enabled) xs -= (m_j * kernel.value(r, h) * (inv * r * e2)) * v_ij;
      }
      a.col(i) = acc + gvec;
      if constexpr (X::enabled) Eigen::Map<Vector>(xsph_.data() + static_cast<std::size_t>(i) * dim) = xsph_eps2_ * xs;
    }
  }

  /// End of a step: pressures from the EOS, maxima for the CFL step, blow-up check.
  void finish() {
    const Index n = particles_.size();
    auto p = particles_.p();
    const auto x = particles_.x();
    const auto v = particles_.v();
    const auto a = particles_.a();
    const auto a_ext = particles_.a_ext();
    const auto rho = particles_.rho();
    Scalar mv = 0, ma = 0;
    int bad = 0;
    SPHFEM_PRAGMA(omp parallel for schedule(static) reduction(max : mv, ma) reduction(| : bad))
    for (Index i = 0; i < n; ++i) {
      const Scalar r = rho[i];
      p[i] = models_.eos.pressure(r);
      const Scalar v2 = v.col(i).squaredNorm();
      const Scalar a2 = (a.col(i) + a_ext.col(i)).squaredNorm();
      // NaN fails every comparison, so `!(... < inf)` catches NaN and infinity.
      const bool ok = r > Scalar(0) && r < inf() && v2 < inf() && a2 < inf() && x.col(i).squaredNorm() < inf();
      bad |= ok ? 0 : 1;
      mv = std::max(mv, v2);
      ma = std::max(ma, a2);
    }
    max_v2_ = mv;
    max_a2_ = ma;
    if (bad) report_blow_up();
  }

  [[noreturn]] void report_blow_up() const {
    const auto x = particles_.x();
    const auto v = particles_.v();
    const auto rho = particles_.rho();
    const auto a = particles_.a();
    for (Index i = 0; i < particles_.size(); ++i) {
      const Scalar r = rho[i];
      if (!(r > Scalar(0) && r < inf() && x.col(i).allFinite() && v.col(i).allFinite() && a.col(i).allFinite()))
        run_failure("sph::Fluid", step_, time_,
                    sphfem::detail::cat("particle id ", particles_.id()[i], " (index ", i, ") blew up: density ", r,
                                ", position (", x.col(i).transpose(), "), velocity (", v.col(i).transpose(), ")"));
    }
    run_failure("sph::Fluid", step_, time_, "external acceleration a_ext is not finite");
  }

  static constexpr Scalar inf() { return std::numeric_limits<Scalar>::infinity(); }

  Particles<S> particles_;
  FluidParams<S> params_;
  Models models_;
  CellList<S> cells_;
  MirrorGhosts<S> ghosts_;
  std::vector<Scalar> pr2_, cs_, xsph_;
  std::array<std::vector<Scalar>, dim> nx_, nv_;
  std::vector<Scalar> nrho_, npr2_, nc_, nm_;
  std::vector<Index> packed_of_, nsrc_, nb_count_;
  std::vector<std::int32_t> nb_;
  std::vector<Scalar> nb_r2_;
  Index cap_ = 0;
  Scalar radius_ = 0, radius2_ = 0, c0_ = 0;
  Scalar alpha_half_ = 0, beta_ = 0, eta2_ = 0, xsph_eps2_ = 0, diff_coef_ = 0;
  Scalar max_v2_ = 0, max_a2_ = 0;
  double time_ = 0;
  long long step_ = 0;
  int since_reorder_ = 0;
};

}  // namespace sphfem::sph
