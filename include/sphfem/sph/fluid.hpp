#pragma once
/// \file
/// The weakly compressible SPH fluid (paper §2.1, METHOD.md §1): its public API, the
/// step with its time integrator policy, and the coupling seam (`a_ext`, the step
/// hook, `predicted_position`). The pair loops (each pair visited once: density rate;
/// acceleration and XSPH), the packed arrays and the deterministic scatter live in
/// `sph/detail/`.

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <sphfem/core/box.hpp>
#include <sphfem/core/error.hpp>
#include <sphfem/core/polygon.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/sph/cell_list.hpp>
#include <sphfem/sph/detail/packed.hpp>
#include <sphfem/sph/detail/pair_loops.hpp>
#include <sphfem/sph/detail/state_checks.hpp>
#include <sphfem/sph/diffusion.hpp>
#include <sphfem/sph/eos.hpp>
#include <sphfem/sph/eos/tait.hpp>
#include <sphfem/sph/integrator.hpp>
#include <sphfem/sph/kernel.hpp>
#include <sphfem/sph/kernels/cubic_spline.hpp>
#include <sphfem/sph/particles.hpp>
#include <sphfem/sph/solid_motion.hpp>
#include <sphfem/sph/step_limit.hpp>
#include <sphfem/sph/viscosity.hpp>
#include <sphfem/sph/wall_particles.hpp>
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
  WallModel wall_model = WallModel::mirror;  ///< how the tank's solid walls act on the fluid (sph/wall_particles.hpp)
  /// Rigid polygonal solids inside the tank (2-D only; simple, not overlapping one
  /// another), modelled by fixed wall particles whatever `wall_model` is.
  std::vector<Polygon<S>> solids{};
  /// Their prescribed motions: none (every solid at rest) or one per solid; the
  /// polygons are the solids as placed at offset zero.
  std::vector<SolidMotion<S>> motions{};
  /// Which solids are no-slip walls (the fluid's velocity relative to the solid
  /// reversed in its wall particles, Adami et al. 2012) rather than free-slip ones:
  /// empty (every solid free-slip) or one flag per solid. Matters most with a
  /// viscosity that acts on shear (`sph::Morris`).
  std::vector<bool> solid_no_slip{};
};

/// The load the fluid puts on a rigid solid, per metre out of plane (2-D).
template <SpaceLike S>
struct SolidLoad {
  typename S::Vector force = S::Vector::Zero();  ///< N/m
  typename S::Scalar moment = 0;                 ///< about the solid's centroid, counter-clockwise positive, N m/m
};

/// A step hook that does nothing (compiles away).
struct NoHook {
  template <class F, class T>
  void operator()(F&, T) const noexcept {}
};

/// A weakly compressible SPH fluid in a tank with free-slip or no-slip walls and
/// periodic axes (`Tank`): mirror ghosts (default) or fixed wall particles
/// (`FluidParams::wall_model`), and rigid polygonal solids inside it
/// (`FluidParams::solids`, fixed wall particles).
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
  /// policy parameter, no particles, a particle outside the tank or inside a solid,
  /// a particle with non-positive density or mass, or a solid that is not simple or
  /// overlaps another. Then reorders the particles by cell and computes the
  /// accelerations of the initial state (`p` from the EOS).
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
    const int layers = static_cast<int>(std::ceil(radius_ / params_.dx));
    const Scalar rho0 = static_cast<Scalar>(models_.eos.rho0);
    const bool mirror = params_.wall_model == WallModel::mirror;
    ghost_tank_ = params_.tank;
    // With wall particles the ghosts are the periodic images alone.
    if (!mirror) ghost_tank_.walls = Tank<S>::none();
    ghosts_on_ = mirror || params_.tank.any_periodic();
    shear_ = params_.tank.any_no_slip();
    for (const bool b : params_.solid_no_slip) shear_ = shear_ || b;
    if (!mirror) walls_.build(params_.tank, params_.dx, layers, rho0);
    for (std::size_t k = 0; k < params_.solids.size(); ++k) {
      const Polygon<S>& solid = params_.solids[k];
      walls_.add_solid(solid, params_.tank, params_.dx, layers, rho0, mirror, radius_,
                       !params_.solid_no_slip.empty() && params_.solid_no_slip[k]);
      solid_bounds_.push_back(solid.bounds());
    }
    moving_ = false;
    for (const SolidMotion<S>& m : params_.motions) moving_ = moving_ || !m.none();
    walls_.move_solids(params_.motions, time_);
    // Wall particles at rest: without ghosts their cell list is built once.
    if (!ghosts_on_ && !moving_) ghost_cells_.build(walls_.size(), [&](Index k) -> Vector { return walls_.position(k); });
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
    StepOps ops{*this, time_ + static_cast<double>(dt)};
    models_.integrator.advance(ops, dt);
    time_ += static_cast<double>(dt);
    ++step_;
    finish();
  }

  /// Replaces the whole particle set between steps, keeping the scene, the walls,
  /// the solids, the time and the step count: a domain decomposition
  /// (sphfem/mpi/distributed_fluid.hpp) hands a rank its owned particles and their
  /// halo this way. Every field comes from `particles` as it is (the rates `a`,
  /// `dρ/dt` as their owners computed them; `p` is recomputed from ρ by the EOS), and
  /// `xsph` holds each particle's XSPH correction (dim × n in particle order, m/s;
  /// empty without XSPH). Nothing is re-evaluated, so the rates stand for the next
  /// step as handed in. Only for integrators that keep nothing per particle
  /// (`I::stateless`). `counted` (<= n; negative: all) is how many leading particles
  /// `solid_crossings()` counts from now on: a rank's owned ones, not its halo copies.
  /// Returns the previous set, whose storage the caller may reuse.
  /// Throws `std::invalid_argument` for an empty set, an `xsph` of the wrong size or
  /// a `counted` above n, `std::runtime_error` for a non-finite field (as a step does).
  Particles<S> replace_particles(Particles<S> particles, std::span<const Scalar> xsph = {}, Index counted = -1)
    requires(I::stateless)
  {
    const Index n = particles.size();
    require(n > 0, "sph::Fluid::replace_particles", "particles", "not be empty", n);
    const std::size_t need = X::enabled ? static_cast<std::size_t>(n * dim) : 0;
    require(xsph.size() == need, "sph::Fluid::replace_particles", "xsph", "hold dim x n corrections with XSPH, else none",
            sphfem::detail::cat(xsph.size(), " values for ", n, " particles"));
    require(counted <= n, "sph::Fluid::replace_particles", "counted", "be at most the particle count",
            sphfem::detail::cat(counted, " for ", n, " particles"));
    counted_ = counted;
    replaced_ = true;
    std::swap(particles_, particles);
    loops_.set_xsph(xsph);
    sorted_ = false;
    finish();
    return particles;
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
    return predict_position(particles_.x().col(i), particles_.v().col(i), particles_.a().col(i),
                            particles_.a_ext().col(i), xsph(i), dt);
  }
  /// The formula of `predicted_position` on given fields (m, m/s, m/s², m/s², m/s, s),
  /// for a copy of the particle held elsewhere: the same operations, so the same bits.
  template <class Pos, class Vel, class Acc, class AccExt, class Xsph>
  [[nodiscard]] static Vector predict_position(const Pos& x, const Vel& v, const Acc& a, const AccExt& a_ext,
                                               const Xsph& xsph, Scalar dt) {
    const Vector acc = a + a_ext;
    return x + dt * (v + (dt / 2) * acc) + dt * xsph;
  }

  /// XSPH velocity correction δv_i of the current configuration (zero without XSPH), m/s.
  [[nodiscard]] Vector xsph(Index i) const {
    if constexpr (X::enabled) return loops_.xsph(i);
    else return Vector::Zero();
  }

  /// `min(C h/(c₀ + max|v|), C √(h/max|a + a_ext|), C Δt_ν)` now, s: the guards'
  /// formula (`step_limit_parts`); Δt_ν is the viscosity's limit under `I`.
  [[nodiscard]] Scalar stable_dt() const {
    return step_limit_parts(params_.cfl, params_.h, c0_, std::sqrt(max_v2_), std::sqrt(max_a2_), viscous_dt_).limit();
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
  /// Gravity, m/s² (the body acceleration in use: `set_gravity`).
  [[nodiscard]] const Vector& gravity() const { return params_.gravity; }
  /// Sets the body acceleration from the next force evaluation on, m/s² (finite):
  /// in the frame of a tank that accelerates by a(t), `g − a(t)` (sloshing). Set it
  /// to its value at the end of the coming step, where the step evaluates the
  /// forces. The change moves the potential energy of the particles where they are,
  /// `−Σ m (g_new − g_old)·x` (over the first `counted` particles where
  /// `replace_particles` was given a count: a rank's share); that is summed in
  /// `gravity_work()` so that energy budgets close, and returned, J. Throws
  /// `std::invalid_argument` on a non-finite g.
  double set_gravity(const Vector& g) {
    require(g.allFinite(), "sph::Fluid::set_gravity", "g", "be finite", g.transpose());
    const Vector dg = g - params_.gravity;
    if (dg.isZero()) return 0;
    const auto x = particles_.x();
    const auto m = particles_.m();
    const Index n = counted_ >= 0 ? counted_ : particles_.size();
    double w = 0;
    for (Index i = 0; i < n; ++i) w -= static_cast<double>(m[i]) * static_cast<double>(dg.dot(x.col(i)));
    gravity_work_ += w;
    params_.gravity = g;
    return w;
  }
  /// The energy the changes of `set_gravity` put into the fluid's potential since
  /// construction, J (2-D: J per m of depth): the work of the frame's inertial force.
  [[nodiscard]] double gravity_work() const { return gravity_work_; }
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
  /// Particles of the second set of the last evaluation: mirror ghosts and wall
  /// particles (the tank's and the solids').
  [[nodiscard]] Index ghost_count() const { return ghosts_.size() + walls_.size(); }
  /// The fixed wall particles with their state of the last evaluation: the tank's
  /// (with `WallModel::fixed_particles`) and the solids'.
  [[nodiscard]] const WallParticles<S>& wall_particles() const { return walls_; }
  /// The pressure load on each solid (`FluidParams::solids` order) in the state of
  /// the last evaluation: minus the pressure part of the momentum sum over the
  /// fluid–solid pairs, `F = Σ_w Σ_f m_f m_w (p_f/ρ_f² + p_w/ρ_w²) ∇_f W_fw`, each
  /// pair's force acting at the wall particle. A solid's images across a mirror wall
  /// are left out: what the fluid presses on them is the floor's load, not the
  /// solid's (tests/sph/solids.test.cpp). The viscous and XSPH terms are left out.
  /// Pairs with the first `counted` fluid particles only, where `replace_particles`
  /// was given a count (a rank's share of a sum over the ranks).
  /// On demand: one pass over the solids' particles and their fluid neighbours.
  [[nodiscard]] std::vector<SolidLoad<S>> solid_loads() const {
    std::vector<SolidLoad<S>> out(params_.solids.size());
    std::vector<Vector> centre;
    for (std::size_t k = 0; k < params_.solids.size(); ++k)
      centre.push_back(params_.solids[k].centroid() +
                       (k < params_.motions.size() ? params_.motions[k].offset(time_) : Vector::Zero()));
    const auto bound = models_.kernel.bind(params_.h);
    const auto x = particles_.x();
    const auto p = particles_.p();
    const auto rho = particles_.rho();
    const auto m = particles_.m();
    // After `replace_particles` the cell list indexes the set it replaced.
    std::optional<CellList<S>> fresh;
    if (replaced_) {
      fresh.emplace(cells_);
      fresh->build(x);
    }
    const CellList<S>& cells = fresh ? *fresh : cells_;
    for (Index w = 0; w < walls_.size(); ++w) {
      const int k = walls_.owner(w);
      if (k < 0 || walls_.mask(w) != 0) continue;
      const Vector xw = walls_.position(w);
      const Scalar pw = walls_.pressure(w) / (walls_.density(w) * walls_.density(w)), mw = walls_.mass(w);
      Vector f = Vector::Zero();
      cells.for_each_candidate(xw, [&](Index j) {
        if (counted_ >= 0 && j >= counted_) return;
        const Vector r = x.col(j) - xw;
        const Scalar r2 = r.squaredNorm();
        if (r2 >= radius2_ || r2 <= Scalar(0)) return;
        const Scalar d = std::sqrt(r2);
        f += (m[j] * mw * (p[j] / (rho[j] * rho[j]) + pw) * bound.derivative(d) / d) * r;
      });
      SolidLoad<S>& load = out[static_cast<std::size_t>(k)];
      load.force += f;
      const Vector arm = xw - centre[static_cast<std::size_t>(k)];
      load.moment += arm[0] * f[1] - arm[1] * f[0];
    }
    return out;
  }
  /// Particles found inside a solid after a drift and put back out
  /// (`reflect_out_of_solids`), since construction: all of them, or the first
  /// `counted` that `replace_particles` was given.
  [[nodiscard]] long long solid_crossings() const { return solid_crossings_; }
  /// Largest speed |v| at the end of the last step, m/s.
  [[nodiscard]] Scalar max_speed() const { return std::sqrt(max_v2_); }
  /// Total fluid mass, kg.
  [[nodiscard]] double total_mass() const { return particles_.m().template cast<double>().sum(); }

  /// Writes or reads (`Ar::loading`, sphfem/io/checkpoint.hpp) the state that one
  /// step hands the next: every particle field in the current order, time, step
  /// count, the reorder phase, the CFL maxima, the XSPH correction of the last
  /// evaluation, the count of particles put back out of solids (and how many of the
  /// particles it counts: `replace_particles`), the gravity in use with
  /// `gravity_work()`, the wall particles' state of the last evaluation (which
  /// `solid_loads` reads), and the integrator's own state (when it has a `serialize`).
  /// The ghosts, cell lists and packed arrays are not archived: the next step rebuilds
  /// them after its drift, before anything reads them (`solid_loads` builds its own
  /// cell list after a read). Read into a fluid built from the same scene (the same
  /// policies and particle count).
  template <class Ar>
  void serialize(Ar& ar) {
    ar(particles_, time_, step_, since_reorder_, sorted_, max_v2_, max_a2_, loops_, solid_crossings_, counted_,
       params_.gravity, gravity_work_, walls_);
    if constexpr (Ar::loading) replaced_ = true;  // the cell list is of the state it was built for
    if constexpr (requires { models_.integrator.serialize(ar); }) models_.integrator.serialize(ar);
  }

 private:
  /// What an integrator may do to the fluid during `advance`.
  struct StepOps {
    Fluid& f;
    double moved_to;  ///< time of the configuration after the drift, s
    Particles<S>& particles() { return f.particles_; }
    Vector xsph(Index i) const { return f.xsph(i); }
    /// After a drift: walls, reorder, neighbours, `dρ/dt` at the new positions, then
    /// `ρ += density_dt · dρ/dt` (when > 0) before the forces are computed.
    void positions_moved(Scalar density_dt = 0) {
      reflect_into_tank(f.params_.tank, f.particles_);
      if (f.moving_) f.walls_.move_solids(f.params_.motions, moved_to);
      if (!f.params_.solids.empty())
        f.solid_crossings_ += reflect_out_of_solids(f.params_.solids, f.solid_bounds_, f.params_.tank, f.params_.dx / 2,
                                                    f.particles_, f.walls_.solid_offsets(), f.walls_.solid_velocities(),
                                                    f.counted_);
      if (++f.since_reorder_ >= f.params_.reorder_every) f.reorder();
      f.evaluate(density_dt);
    }
  };

  static CellList<S> validated_grid(const FluidParams<S>& params) {
    require_positive(params.h, "sph::Fluid", "h");
    params.tank.validate();
    const Scalar r = support_radius(K{}, params.h);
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
    require(params_.wall_model == WallModel::mirror || params_.wall_model == WallModel::fixed_particles, where,
            "wall_model", "be mirror or fixed_particles", static_cast<int>(params_.wall_model));
    models_.eos.validate(), models_.viscosity.validate(), models_.xsph.validate();
    models_.diffusion.validate(), models_.integrator.validate();
    detail::validate_particles(particles_, params_.tank.box, where);
    if (params_.tank.any_periodic()) {
      const Scalar r = support_radius(K{}, params_.h);
      for (int k = 0; k < dim; ++k) {
        const Scalar length = params_.tank.box.hi[k] - params_.tank.box.lo[k];
        require(!params_.tank.periodic[static_cast<std::size_t>(k)] || length >= 2 * r, where,
                sphfem::detail::cat("tank.box along periodic axis ", k), "be at least two support radii long",
                sphfem::detail::cat(length, " m against 2 x ", r, " m"));
      }
    }
    const std::size_t count = params_.solids.size();
    for (std::size_t k = 0; k < count; ++k) {
      const Polygon<S>& a = params_.solids[k];
      a.validate(where, sphfem::detail::cat("solids[", k, "]"));
      for (std::size_t l = 0; l < k; ++l)
        require(!overlap(a, params_.solids[l]), where, sphfem::detail::cat("solids[", k, "]"), "not overlap another solid",
                sphfem::detail::cat("solids[", l, "]"));
    }
    require(params_.motions.empty() || params_.motions.size() == count, where, "motions", "be empty or one per solid",
            sphfem::detail::cat(params_.motions.size(), " motions for ", count, " solids"));
    require(params_.solid_no_slip.empty() || params_.solid_no_slip.size() == count, where, "solid_no_slip",
            "be empty or one per solid", sphfem::detail::cat(params_.solid_no_slip.size(), " flags for ", count, " solids"));
    for (std::size_t k = 0; k < params_.motions.size(); ++k) {
      const std::string name = sphfem::detail::cat("motions[", k, "]");
      params_.motions[k].validate(where, name);
      check_motion_in_tank(params_.solids[k], params_.motions[k], name);
    }
    for (std::size_t k = 0; k < count; ++k) {
      // Where the solid is at the start (its offset at t = 0).
      const Vector d = k < params_.motions.size() ? params_.motions[k].offset(time_) : Vector::Zero();
      const Polygon<S>& solid = params_.solids[k];
      for (Index i = 0; i < particles_.size(); ++i) {
        const Vector x = particles_.x().col(i) - d;
        require(!solid.contains(x) || solid.boundary_distance(x) <= Scalar(0), where, "particles",
                "lie outside every solid", sphfem::detail::cat("particle ", i, " in solids[", k, "]"));
      }
    }
  }

  /// Refuses a motion that takes a vertex of `solid` through a solid tank wall: at
  /// every point of its table, with the sinusoid's amplitude either way.
  void check_motion_in_tank(const Polygon<S>& solid, const SolidMotion<S>& m, const std::string& name) const {
    std::vector<Vector> at = m.offsets;
    if (at.empty()) at.push_back(Vector::Zero());
    const Tank<S>& t = params_.tank;
    const Scalar tol = (t.box.hi - t.box.lo).norm() * Scalar(1e-9);
    for (const Vector& d : at)
      for (const Scalar sign : {Scalar(-1), Scalar(1)})
        for (const Vector& v : solid.vertices) {
          const Vector q = v + d + sign * m.amplitude;
          for (int a = 0; a < dim; ++a) {
            if (!(t.wall(a, 0) && q[a] < t.box.lo[a] - tol) && !(t.wall(a, 1) && q[a] > t.box.hi[a] + tol)) continue;
            std::string at = "a vertex reaches (";
            for (int c = 0; c < dim; ++c) at += sphfem::detail::cat(c ? ", " : "", q[c]);
            invalid("sph::Fluid", name, "keep the solid inside the tank's solid walls", at + ")");
          }
        }
  }

  void setup_constants() {
    radius_ = support_radius(models_.kernel, params_.h);
    radius2_ = radius_ * radius_;
    c0_ = static_cast<Scalar>(models_.eos.c0);
    viscous_dt_ = static_cast<Scalar>(
        viscous_step<I>(models_.viscosity, static_cast<double>(params_.h), static_cast<double>(models_.eos.c0)));
    loops_.configure(models_.viscosity, models_.xsph, models_.diffusion, params_.h, c0_);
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
    const bool ghosts = ghosts_on_;
    if (ghosts) ghosts_.generate(ghost_tank_, particles_, radius_);
    // Right after a reorder the particles are in cell order and the list is current.
    if (!sorted_) cells_.build(particles_.x());
    sorted_ = false;
    replaced_ = false;
    const Index g = ghosts_.size();
    if (!ghosts && moving_) ghost_cells_.build(walls_.size(), [&](Index k) -> Vector { return walls_.position(k); });
    if (ghosts) {
      if (walls_.size() == 0) ghost_cells_.build(g, [&](Index k) -> Vector { return ghosts_.position(k); });
      else
        ghost_cells_.build(g + walls_.size(),
                           [&](Index k) -> Vector { return k < g ? ghosts_.position(k) : walls_.position(k - g); });
    }
    if (walls_.size() > 0) {
      // The wall particles' state from the fluid's current positions and densities
      // (kept through a density update within the evaluation).
      visit_eos(eos_, [&](const auto& pressure_of) {
        walls_.extrapolate(cells_, particles_, models_.kernel.bind(params_.h), pressure_of, models_.eos,
                           params_.gravity, radius_);
      });
    }
    detail::pack(fluid_, ghost_, particles_, cells_, ghosts_, walls_, ghost_cells_, eos_, shear_);
    loops_.plan(cells_, n);
    loops_.density(cells_, ghost_cells_, fluid_, ghost_, particles_, models_.kernel, params_.h, radius2_, density_dt, eos_);
    loops_.forces(fluid_, ghost_, particles_, models_.kernel, params_.h, params_.gravity);
  }

  /// End of a step: pressures from the EOS, maxima for the CFL step, blow-up check.
  void finish() {
    const auto scan = detail::end_of_step(particles_, eos_);
    max_v2_ = scan.max_v2;
    max_a2_ = scan.max_a2;
    if (scan.bad) detail::report_blow_up(particles_, "sph::Fluid", step_, time_);
  }

  Particles<S> particles_;
  FluidParams<S> params_;
  Models models_;
  CellList<S> cells_;
  MirrorGhosts<S> ghosts_;
  Tank<S> ghost_tank_;     // what the ghosts mirror: the tank, or only its periodic ends (wall particles)
  bool ghosts_on_ = false;  // mirror walls or a periodic axis
  bool shear_ = false;      // a no-slip wall or solid: the viscous terms see other wall velocities
  WallParticles<S> walls_;
  CellList<S> ghost_cells_;  // of the second set: ghosts, then wall particles
  std::vector<Box<S>> solid_bounds_;  // of params_.solids
  bool moving_ = false;  // a solid has a motion
  decltype(bind_eos(std::declval<const E&>())) eos_;  // the EOS bound once, for the per-particle calls
  detail::Packed<S> fluid_, ghost_;  // particles and ghosts in cell order, for the pair loops
  detail::PairLoops<S, K, V, X, Dd> loops_;
  Scalar radius_ = 0, radius2_ = 0, c0_ = 0, viscous_dt_ = 0;
  Scalar max_v2_ = 0, max_a2_ = 0;
  double time_ = 0;
  long long step_ = 0;
  long long solid_crossings_ = 0;
  Index counted_ = -1;     // see replace_particles
  bool replaced_ = false;  // the particles were replaced after the last evaluation
  double gravity_work_ = 0;  // see gravity_work()
  int since_reorder_ = 0;
  bool sorted_ = false;  ///< the particles were reordered after they last moved
};

}  // namespace sphfem::sph
