#pragma once
/// \file
/// The weakly compressible SPH fluid (paper §2.1, METHOD.md §1): pair loops that
/// visit each pair once (density rate; acceleration and XSPH); mirror-particle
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
        cells_(validated_grid(params)),
        ghost_cells_(cells_),
        eos_(bind_eos(models_.eos)) {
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

  /// Recomputes the rates of the current configuration without advancing time:
  /// mirror ghosts, cell lists, packed arrays and the two pair passes (dρ/dt, then
  /// the accelerations and the XSPH correction), as a step does after its drift.
  /// For microbenchmarks of the pair loops, and after editing the particles in
  /// place (positions, velocities, densities) between steps.
  void evaluate_rates() { evaluate(); }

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
  /// Particle data packed in cell order, one array per field and component, so the
  /// pair loops stream through memory. `source[s]` is the fluid particle behind entry s.
  using Arr = std::array<Scalar, dim>;
  static Scalar dot(const Arr& a, const Arr& b) {
    Scalar r = a[0] * b[0];
    unroll<dim - 1>([&](auto k) { r += a[k + 1] * b[k + 1]; });
    return r;
  }

  struct Packed {
    std::array<std::vector<Scalar>, dim> xs, vs;
    std::vector<Scalar> rho, pr2, c, m;
    std::vector<Index> source;

    void resize(Index count) {
      const std::size_t u = static_cast<std::size_t>(count);
      for (int k = 0; k < dim; ++k) xs[k].resize(u), vs[k].resize(u);
      rho.resize(u), pr2.resize(u), c.resize(u), m.resize(u), source.resize(u);
    }
    template <class Eq>
    void set(Index s, Index src, const Vector& x, const Vector& v, Scalar rho_s, const Eq& eos, Scalar m_s) {
      const std::size_t u = static_cast<std::size_t>(s);
      for (int k = 0; k < dim; ++k) xs[k][u] = x[k], vs[k][u] = v[k];
      m[u] = m_s, source[u] = src;
      set_density(u, rho_s, eos);
    }
    /// ρ, and P/ρ² and c from the EOS.
    template <class Eq>
    void set_density(std::size_t u, Scalar rho_s, const Eq& eos) {
      rho[u] = rho_s;
      pr2[u] = eos.pressure(rho_s) / (rho_s * rho_s);
      c[u] = eos.sound_speed(rho_s);
    }
    /// ρ, P/ρ², c again from the fluid particles behind the entries. Inside a parallel
    /// region; no barrier at its end.
    template <class Rho, class Eq>
    void refresh_nowait(const Rho& rho_f, const Eq& eos) {
      const Index count = static_cast<Index>(source.size());
      SPHFEM_PRAGMA(omp for schedule(static) nowait)
      for (Index s = 0; s < count; ++s) {
        const std::size_t u = static_cast<std::size_t>(s);
        set_density(u, rho_f[source[u]], eos);
      }
    }

    /// Raw read-only pointers for the pair loops.
    struct View {
      std::array<const Scalar*, dim> px, pv;
      const Scalar* __restrict rho;
      const Scalar* __restrict pr2;
      const Scalar* __restrict c;
      const Scalar* __restrict m;
      Vector x(Index t) const {
        Vector r;
        for (int k = 0; k < dim; ++k) r[k] = px[k][t];
        return r;
      }
      /// `d = xi - x_t`, `e = vi - v_t` component by component: plain scalar code, which
      /// beats 2-wide packed Eigen arithmetic (lane shuffles) in the 2-D pair loops.
      void diff(const Arr& xi, const Arr& vi, Index t, Arr& d, Arr& e) const {
        unroll<dim>([&](auto k) { d[k] = xi[k] - px[k][t]; });
        unroll<dim>([&](auto k) { e[k] = vi[k] - pv[k][t]; });
      }
      Arr xa(Index t) const {
        Arr r;
        unroll<dim>([&](auto k) { r[k] = px[k][t]; });
        return r;
      }
      Arr va(Index t) const {
        Arr r;
        unroll<dim>([&](auto k) { r[k] = pv[k][t]; });
        return r;
      }
      /// Starts from the first square, not from 0: without fast-math `0 + d²` is an
      /// add the compiler must keep (it is not `d²` for d² = -0), one more latency in
      /// the hottest loop of a step.
      Scalar dist2(const Arr& xi, Index t) const {
        const Scalar d0 = xi[0] - px[0][t];
        Scalar r2 = d0 * d0;
        unroll<dim - 1>([&](auto k) {
          const Scalar d = xi[k + 1] - px[k + 1][t];
          r2 += d * d;
        });
        return r2;
      }
    };
    View view() const {
      View w{{}, {}, rho.data(), pr2.data(), c.data(), m.data()};
      for (int k = 0; k < dim; ++k) w.px[k] = xs[k].data(), w.pv[k] = vs[k].data();
      return w;
    }
  };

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
    // The messages name the particle, so they are formatted only for a failing one
    // (formatting three per particle took 1.1 s per 10^6 particles).
    const auto positive = [](Scalar a) { return std::isfinite(static_cast<double>(a)) && a > Scalar(0); };
    for (Index i = 0; i < n; ++i) {
      const Vector xi = x.col(i);
      if (!xi.allFinite() || !params_.tank.box.contains(xi))
        invalid(where, sphfem::detail::cat("position of particle ", i), "lie inside the tank", xi.transpose());
      if (!v.col(i).allFinite())
        invalid(where, sphfem::detail::cat("velocity of particle ", i), "be finite", v.col(i).transpose());
      if (!positive(rho[i])) require_positive(rho[i], where, sphfem::detail::cat("density of particle ", i));
      if (!positive(m[i])) require_positive(m[i], where, sphfem::detail::cat("mass of particle ", i));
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
    cells_.mark_sorted();
    sorted_ = true;
  }

  /// Ghosts, cell lists of the fluid and of the ghosts, packed arrays in cell order,
  /// then the two passes over each pair once: density rate; optionally
  /// `ρ += density_dt · dρ/dt`; forces and XSPH.
  void evaluate(Scalar density_dt = 0) {
    const Index n = particles_.size();
    ghosts_.generate(params_.tank, particles_, radius_);
    const Index g = ghosts_.size();
    const auto x = particles_.x();
    const auto v = particles_.v();
    const auto rho = particles_.rho();
    const auto m = particles_.m();
    // Right after a reorder the particles are in cell order and the list is current.
    if (!sorted_) cells_.build(x);
    sorted_ = false;
    ghost_cells_.build(g, [&](Index k) -> Vector { return ghosts_.position(k); });

    // Packed arrays in cell order, one per component, so the pair loops stream; P/ρ²
    // and c from the EOS as each entry is packed (a ghost repeats its source's: cheaper
    // than a pass over the particles and one more barrier).
    fluid_.resize(n);
    ghost_.resize(g);
    const auto forder = cells_.order();
    const auto gorder = ghost_cells_.order();
    // The EOS in its cheapest form (visit_eos), chosen once for the loops.
    visit_eos(eos_, [&](const auto& eos) {
      SPHFEM_PRAGMA(omp parallel)
      {
        SPHFEM_PRAGMA(omp for schedule(static) nowait)
        for (Index s = 0; s < n; ++s) {
          const Index i = forder[static_cast<std::size_t>(s)];
          fluid_.set(s, i, x.col(i), v.col(i), rho[i], eos, m[i]);
        }
        SPHFEM_PRAGMA(omp for schedule(static))
        for (Index s = 0; s < g; ++s) {
          const Index k = gorder[static_cast<std::size_t>(s)];
          const Index i = ghosts_.source(k);
          ghost_.set(s, i, ghosts_.position(k), MirrorGhosts<S>::reflect_velocity(v.col(i), ghosts_.mask(k)), rho[i], eos,
                     m[i]);
        }
      }
    });
    plan_chunks();
    density_pass(density_dt);
    force_pass();
  }

  /// The candidate ranges of one particle's search: at most one per row of a 3^D
  /// stencil (empty ones dropped), with their total length.
  struct Ranges {
    static constexpr int capacity = dim == 2 ? 3 : 9;
    std::array<Index, capacity> lo, hi;
    int count = 0;
    Index total = 0;
    void add(Index b, Index e) {
      if (e <= b) return;
      lo[static_cast<std::size_t>(count)] = b, hi[static_cast<std::size_t>(count)] = e, ++count, total += e - b;
    }
  };

  /// Calls `f(begin, end)` for the ranges of packed fluid particles that particle `s`
  /// (in cell `c`) pairs with: the later ones of its own cell and of the next cell
  /// along axis 0, and the "forward" half of the other neighbour cells, so that every
  /// pair of neighbouring cells is visited from one side only.
  template <class F>
  void for_each_forward_range(Index s, const IVector& c, F&& f) const {
    IVector lo = c, hi = c;
    hi[0] += 1;
    cells_.for_each_range(lo, hi, [&](Index b, Index e) { f(std::max(b, s + 1), e); });
    lo[0] = c[0] - 1;
    lo[1] = hi[1] = c[1] + 1;
    cells_.for_each_range(lo, hi, f);
    if constexpr (dim == 3) {
      lo[1] = c[1] - 1;
      lo[2] = hi[2] = c[2] + 1;
      cells_.for_each_range(lo, hi, f);
    }
  }

  /// Splits the packed fluid particles into fixed chunks (their size depends on n
  /// only, never on the thread count). A chunk scatters its pairs' contributions into
  /// its own buffer covering [begin, reach), and a particle's sum adds the buffers of
  /// the chunks covering it in chunk order: pairs are computed once, and the result
  /// is the same bit for bit on any number of threads.
  void plan_chunks() {
    const Index n = particles_.size();
    chunk_ = std::clamp<Index>(n / 32, 256, 4096);
    const Index chunks = (n + chunk_ - 1) / chunk_;
    reach_.assign(static_cast<std::size_t>(chunks), 0);
    const auto start = cells_.cell_start();
    const auto cell_of = cells_.cell_of();
    const auto forder = cells_.order();
    const IVector top = cells_.cells() - IVector::Ones();
    SPHFEM_OMP_FOR
    for (Index c = 0; c < chunks; ++c) {
      const Index b = c * chunk_, e = std::min(n, b + chunk_);
      // A forward stencil ends with the (+1, ..., +1) neighbour cell, clamped into the
      // grid. The packed entries are in cell order and their cells are binned already,
      // so the corner is found once per cell, not from every position.
      Index r = e, last = -1;
      for (Index s = b; s < e; ++s) {
        const Index cell = cell_of[static_cast<std::size_t>(forder[static_cast<std::size_t>(s)])];
        if (cell == last) continue;
        last = cell;
        const IVector cc = (cells_.coords_of(cell) + IVector::Ones()).cwiseMin(top);
        r = std::max(r, start[static_cast<std::size_t>(cells_.linear(cc)) + 1]);
      }
      reach_[static_cast<std::size_t>(c)] = r;
    }
    for (std::size_t c = 1; c < reach_.size(); ++c) reach_[c] = std::max(reach_[c], reach_[c - 1]);
    offset_.assign(reach_.size() + 1, 0);
    for (std::size_t c = 0; c < reach_.size(); ++c)
      offset_[c + 1] = offset_[c] + (reach_[c] - static_cast<Index>(c) * chunk_);
  }

  /// Sum over the chunk buffers covering packed particle `s`, in chunk order, of
  /// `width` interleaved fields: `out[k] = Σ_c buffer_c[s][k]`.
  template <int width>
  void gather_chunks(Index s, Scalar* out) const {
    const Index own = s / chunk_;
    Index c = own;
    while (c > 0 && reach_[static_cast<std::size_t>(c - 1)] > s) --c;
    for (int k = 0; k < width; ++k) out[k] = 0;
    for (; c <= own; ++c) {
      const Scalar* b = buffer_.data() + static_cast<std::size_t>(offset_[static_cast<std::size_t>(c)] * width +
                                                                    (s - c * chunk_) * width);
      for (int k = 0; k < width; ++k) out[k] += b[k];
    }
  }

  /// Pass 1 at the new positions: neighbour lists (a branch-free distance pass keeps
  /// the forward fluid candidates and every ghost candidate inside the support) and the
  /// density rate `dρ/dt` (continuity, plus δ-SPH diffusion), each fluid pair once.
  /// With `density_dt > 0`, then `ρ += density_dt · dρ/dt` and the packed ρ, P/ρ², c.
  void density_pass(Scalar density_dt) {
    const Index n = particles_.size();
    auto drho = particles_.drho();
    const Scalar h_shared = params_.h, r2max_shared = radius2_, eta2_shared = eta2_, diff_shared = diff_coef_;
    const K kernel_shared = models_.kernel;
    const Index chunks = static_cast<Index>(reach_.size());
    const auto F_shared = fluid_.view();
    const auto G_shared = ghost_.view();
    lists_.resize(static_cast<std::size_t>(chunks));
    pair_f_.resize(static_cast<std::size_t>(chunks));
    if constexpr (X::enabled) pair_r_.resize(static_cast<std::size_t>(chunks));
    nb_begin_.resize(static_cast<std::size_t>(n));
    nb_count_.resize(static_cast<std::size_t>(2 * n));
    // Grown, never shrunk: the force pass needs `width` times more, and resizing back
    // and forth would clear the tail serially every step.
    if (buffer_.size() < static_cast<std::size_t>(offset_.back())) buffer_.resize(static_cast<std::size_t>(offset_.back()));
    SPHFEM_PRAGMA(omp parallel for schedule(dynamic, 1))
    for (Index c = 0; c < chunks; ++c) {
      const Index b = c * chunk_, e = std::min(n, b + chunk_);
      // Each chunk clears its own buffer, in parallel.
      std::fill(buffer_.begin() + offset_[static_cast<std::size_t>(c)], buffer_.begin() + offset_[static_cast<std::size_t>(c) + 1],
                Scalar(0));
      Scalar* __restrict buf = buffer_.data() + offset_[static_cast<std::size_t>(c)] - b;
      // Thread-local copies (stores through `buf` cannot alias them) and the kernel
      // bound to h: no division for the kernel in the pair loop.
      const auto kernel = kernel_shared.bind(h_shared);
      const Scalar r2max = r2max_shared, eta2 = eta2_shared, diff_coef = diff_shared;
      // The views too: the shared ones live in the spawning frame, and their pointers
      // would be reloaded through it after every store to `buf`.
      const auto F = F_shared;
      const auto G = G_shared;
      // The chunk's lists, back to back: fluid neighbours, then ghost neighbours.
      std::vector<std::int32_t>& ids = lists_[static_cast<std::size_t>(c)];
      // Per listed pair, what the force pass reuses: ∇W/r, and r where XSPH needs W(r).
      std::vector<Scalar>& fs = pair_f_[static_cast<std::size_t>(c)];
      std::size_t used = 0;
      for (Index s = b; s < e; ++s) {
        const Arr xi = F.xa(s), vi = F.va(s);
        const Scalar rho_i = F.rho[s], m_i = F.m[s];
        const IVector cell = cells_.cell_coords(F.x(s));
        const IVector glo = cell - IVector::Ones(), ghi = cell + IVector::Ones();
        // The candidate ranges once (forward fluid cells, all ghost cells), then room for
        // every candidate, so the distance pass below can store without a branch.
        Ranges fr, gr;
        for_each_forward_range(s, cell, [&](Index lo, Index hi) { fr.add(lo, hi); });
        ghost_cells_.for_each_range(glo, ghi, [&](Index lo, Index hi) { gr.add(lo, hi); });
        const Index candidates = fr.total + gr.total;
        if (used + static_cast<std::size_t>(candidates) > ids.size())
          ids.resize(std::max(2 * ids.size(), used + static_cast<std::size_t>(candidates)));
        if (fs.size() < ids.size()) fs.resize(ids.size());
        Scalar* __restrict fl = fs.data() + used;
        [[maybe_unused]] Scalar* __restrict rl = nullptr;
        if constexpr (X::enabled) {
          std::vector<Scalar>& rs = pair_r_[static_cast<std::size_t>(c)];
          if (rs.size() < ids.size()) rs.resize(ids.size());
          rl = rs.data() + used;
        }
        std::int32_t* __restrict bl = ids.data() + used;
        Index nf = 0;
        for (int k = 0; k < fr.count; ++k)
          for (Index t = fr.lo[static_cast<std::size_t>(k)], hi = fr.hi[static_cast<std::size_t>(k)]; t < hi; ++t) {
            const Scalar r2 = F.dist2(xi, t);
            bl[nf] = static_cast<std::int32_t>(t);
            nf += (r2 < r2max) & (r2 > Scalar(0));
          }
        Index ng = 0;
        std::int32_t* __restrict bg = bl + nf;
        for (int k = 0; k < gr.count; ++k)
          for (Index t = gr.lo[static_cast<std::size_t>(k)], hi = gr.hi[static_cast<std::size_t>(k)]; t < hi; ++t) {
            const Scalar r2 = G.dist2(xi, t);
            bg[ng] = static_cast<std::int32_t>(t);
            ng += (r2 < r2max) & (r2 > Scalar(0));
          }
        nb_begin_[static_cast<std::size_t>(s)] = static_cast<Index>(used);
        nb_count_[static_cast<std::size_t>(2 * s)] = nf;
        nb_count_[static_cast<std::size_t>(2 * s + 1)] = ng;
        used += static_cast<std::size_t>(nf + ng);
        Scalar dr = 0;
        for (Index q = 0; q < nf; ++q) {
          const Index t = bl[q];
          Arr x_ij, v_ij;
          F.diff(xi, vi, t, x_ij, v_ij);
          const Scalar r2 = dot(x_ij, x_ij), r = std::sqrt(r2);
          const Scalar f = kernel.derivative(r) / r;  // ∇_i W_ij = f x_ij
          fl[q] = f;
          if constexpr (X::enabled) rl[q] = r;
          const Scalar w = f * dot(v_ij, x_ij);
          Scalar to_i = F.m[t] * w, to_j = m_i * w;
          if constexpr (Dd::enabled) {
            const Scalar d = diff_coef * (F.rho[t] - rho_i) * (-f * r2) / (r2 + eta2);
            to_i += d * F.m[t] / F.rho[t];
            to_j -= d * m_i / rho_i;
          }
          dr += to_i;
          buf[t] += to_j;
        }
        for (Index q = 0; q < ng; ++q) {
          const Index t = bg[q];
          Arr x_ij, v_ij;
          G.diff(xi, vi, t, x_ij, v_ij);
          const Scalar r2 = dot(x_ij, x_ij), r = std::sqrt(r2);
          const Scalar f = kernel.derivative(r) / r;
          fl[nf + q] = f;
          if constexpr (X::enabled) rl[nf + q] = r;
          dr += G.m[t] * f * dot(v_ij, x_ij);
          if constexpr (Dd::enabled) dr += diff_coef * (G.rho[t] - rho_i) * (-f * r2) / (r2 + eta2) * G.m[t] / G.rho[t];
        }
        buf[s] += dr;
      }
    }
    if (!(density_dt > Scalar(0))) {
      SPHFEM_OMP_FOR
      for (Index s = 0; s < n; ++s) {
        Scalar d;
        gather_chunks<1>(s, &d);
        drho[fluid_.source[static_cast<std::size_t>(s)]] = d;
      }
      return;
    }
    // The density update and the packed fluid entries in the same loop as the sums;
    // the ghosts read their sources' new ρ after the barrier.
    auto rho = particles_.rho();
    visit_eos(eos_, [&](const auto& eos) {
      SPHFEM_PRAGMA(omp parallel)
      {
        SPHFEM_PRAGMA(omp for schedule(static))
        for (Index s = 0; s < n; ++s) {
          Scalar d;
          gather_chunks<1>(s, &d);
          const std::size_t u = static_cast<std::size_t>(s);
          const Index i = fluid_.source[u];
          drho[i] = d;
          rho[i] += density_dt * d;
          fluid_.set_density(u, rho[i], eos);
        }
        ghost_.refresh_nowait(rho, eos);
      }
    });
  }

  /// Pass 2 over the stored lists, each fluid pair once: acceleration (pressure,
  /// viscosity, gravity) and the XSPH correction.
  void force_pass() {
    constexpr int width = X::enabled ? 2 * dim : dim;
    const Index n = particles_.size();
    auto a = particles_.a();
    if constexpr (X::enabled) xsph_.resize(static_cast<std::size_t>(n * dim));
    const Scalar h_shared = params_.h;
    const Vector gvec = params_.gravity;
    const K kernel_shared = models_.kernel;
    const Scalar eta2_shared = eta2_, alpha_half_shared = alpha_half_, beta_shared = beta_;
    const Index chunks = static_cast<Index>(reach_.size());
    const auto F_shared = fluid_.view();
    const auto G_shared = ghost_.view();
    if (buffer_.size() < static_cast<std::size_t>(offset_.back() * width))
      buffer_.resize(static_cast<std::size_t>(offset_.back() * width));
    SPHFEM_PRAGMA(omp parallel for schedule(dynamic, 1))
    for (Index c = 0; c < chunks; ++c) {
      const Index b = c * chunk_, e = std::min(n, b + chunk_);
      std::fill(buffer_.begin() + offset_[static_cast<std::size_t>(c)] * width,
                buffer_.begin() + offset_[static_cast<std::size_t>(c) + 1] * width, Scalar(0));
      Scalar* __restrict buf = buffer_.data() + (offset_[static_cast<std::size_t>(c)] - b) * width;
      // The pair terms: `pf` multiplies x_ij in the acceleration, `xw` multiplies v_ij in
      // XSPH; both symmetric in i and j apart from the neighbour's mass. `f` = ∇W/r and
      // `r` come from the density pass (the positions have not moved since), so no
      // square root and no kernel derivative here; the bare set needs no division. The
      // closure is local to the thread's loop and holds copies (no store through `buf`
      // can alias them) and the kernel bound to h.
      const auto pair = [kernel = kernel_shared.bind(h_shared), h = h_shared, eta2 = eta2_shared, alpha_half = alpha_half_shared,
                         beta = beta_shared](const Arr& x_ij, const Arr& v_ij, Scalar f, [[maybe_unused]] Scalar r,
                                             Scalar rho_i, Scalar pr2_i, Scalar c_i, Scalar rho_j, Scalar pr2_j, Scalar c_j,
                                             Scalar& pf, Scalar& xw) {
        Scalar pij = pr2_i + pr2_j;
        if constexpr (V::enabled) {
          const Scalar rho_sum = rho_i + rho_j;
          // One division for 1/(ρ_i+ρ_j) and 1/(r²+η²).
          const Scalar e2 = dot(x_ij, x_ij) + eta2;
          const Scalar inv = Scalar(1) / (rho_sum * e2);
          // Only approaching pairs (v_ij·x_ij < 0) feel the viscosity: μ = 0 otherwise.
          const Scalar mu = h * std::min(dot(v_ij, x_ij), Scalar(0)) * (inv * rho_sum);
          pij += (-alpha_half * (c_i + c_j) * mu + beta * mu * mu) * Scalar(2) * (inv * e2);
          if constexpr (X::enabled) xw = kernel.value(r) * (inv * e2);
        } else if constexpr (X::enabled) {
          xw = kernel.value(r) / (rho_i + rho_j);
        }
        pf = pij * f;
      };
      const auto F = F_shared;
      const auto G = G_shared;
      for (Index s = b; s < e; ++s) {
        const Arr xi = F.xa(s), vi = F.va(s);
        const Scalar rho_i = F.rho[s], pr2_i = F.pr2[s], c_i = F.c[s], m_i = F.m[s];
        const Index nf = nb_count_[static_cast<std::size_t>(2 * s)], ng = nb_count_[static_cast<std::size_t>(2 * s + 1)];
        const std::int32_t* __restrict bf = lists_[static_cast<std::size_t>(c)].data() + nb_begin_[static_cast<std::size_t>(s)];
        const std::int32_t* __restrict bg = bf + nf;
        const Scalar* __restrict ff = pair_f_[static_cast<std::size_t>(c)].data() + nb_begin_[static_cast<std::size_t>(s)];
        [[maybe_unused]] const Scalar* __restrict rr = nullptr;
        if constexpr (X::enabled) rr = pair_r_[static_cast<std::size_t>(c)].data() + nb_begin_[static_cast<std::size_t>(s)];
        Arr acc{}, xs{};
        for (Index q = 0; q < nf; ++q) {
          const Index t = bf[q];
          Arr x_ij, v_ij;
          F.diff(xi, vi, t, x_ij, v_ij);
          Scalar pf, xw = 0;
          pair(x_ij, v_ij, ff[q], X::enabled ? rr[q] : Scalar(0), rho_i, pr2_i, c_i, F.rho[t], F.pr2[t], F.c[t], pf, xw);
          const Scalar m_j = F.m[t];
          Scalar* bt = buf + t * width;
          // Own sums first, then the neighbour's: the stores to `bt` stay adjacent, so
          // the compiler can pack them into one vector update.
          const Scalar to_i = m_j * pf, to_j = m_i * pf;
          unroll<dim>([&](auto k) { acc[k] -= to_i * x_ij[k]; });
          unroll<dim>([&](auto k) { bt[k] += to_j * x_ij[k]; });
          if constexpr (X::enabled) {
            unroll<dim>([&](auto k) { xs[k] -= (m_j * xw) * v_ij[k]; });
            unroll<dim>([&](auto k) { bt[dim + k] += (m_i * xw) * v_ij[k]; });
          }
        }
        for (Index q = 0; q < ng; ++q) {
          const Index t = bg[q];
          Arr x_ij, v_ij;
          G.diff(xi, vi, t, x_ij, v_ij);
          Scalar pf, xw = 0;
          pair(x_ij, v_ij, ff[nf + q], X::enabled ? rr[nf + q] : Scalar(0), rho_i, pr2_i, c_i, G.rho[t], G.pr2[t], G.c[t], pf,
               xw);
          unroll<dim>([&](auto k) { acc[k] -= (G.m[t] * pf) * x_ij[k]; });
          if constexpr (X::enabled) unroll<dim>([&](auto k) { xs[k] -= (G.m[t] * xw) * v_ij[k]; });
        }
        Scalar* bs = buf + s * width;
        unroll<dim>([&](auto k) { bs[k] += acc[k]; });
        if constexpr (X::enabled) unroll<dim>([&](auto k) { bs[dim + k] += xs[k]; });
      }
    }
    SPHFEM_OMP_FOR
    for (Index s = 0; s < n; ++s) {
      std::array<Scalar, width> sum;
      gather_chunks<width>(s, sum.data());
      const Index i = fluid_.source[static_cast<std::size_t>(s)];
      for (int k = 0; k < dim; ++k) a(k, i) = sum[static_cast<std::size_t>(k)] + gvec[k];
      if constexpr (X::enabled)
        for (int k = 0; k < dim; ++k)
          xsph_[static_cast<std::size_t>(i * dim + k)] = xsph_eps2_ * sum[static_cast<std::size_t>(dim + k)];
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
    visit_eos(eos_, [&](const auto& eos) {
      SPHFEM_PRAGMA(omp parallel for schedule(static) reduction(max : mv, ma) reduction(| : bad))
      for (Index i = 0; i < n; ++i) {
        const Scalar r = rho[i];
        p[i] = eos.pressure(r);
        const Scalar v2 = v.col(i).squaredNorm();
        const Scalar a2 = (a.col(i) + a_ext.col(i)).squaredNorm();
        // NaN fails every comparison, so `!(... < inf)` catches NaN and infinity.
        const bool ok = r > Scalar(0) && r < inf() && v2 < inf() && a2 < inf() && x.col(i).squaredNorm() < inf();
        bad |= ok ? 0 : 1;
        mv = std::max(mv, v2);
        ma = std::max(ma, a2);
      }
    });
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
  CellList<S> ghost_cells_;
  decltype(bind_eos(std::declval<const E&>())) eos_;  // the EOS bound once, for the per-particle calls
  std::vector<Scalar> xsph_;
  Packed fluid_, ghost_;
  std::vector<Index> reach_, offset_, nb_count_;
  std::vector<Scalar> buffer_;
  std::vector<std::vector<std::int32_t>> lists_;
  std::vector<std::vector<Scalar>> pair_f_, pair_r_;  // per listed pair: ∇W/r, and r (with XSPH)
  std::vector<Index> nb_begin_;
  Index chunk_ = 256;
  Scalar radius_ = 0, radius2_ = 0, c0_ = 0;
  Scalar alpha_half_ = 0, beta_ = 0, eta2_ = 0, xsph_eps2_ = 0, diff_coef_ = 0;
  Scalar max_v2_ = 0, max_a2_ = 0;
  double time_ = 0;
  long long step_ = 0;
  int since_reorder_ = 0;
  bool sorted_ = false;  ///< the particles were reordered after they last moved
};

}  // namespace sphfem::sph
