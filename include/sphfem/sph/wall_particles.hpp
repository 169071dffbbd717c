#pragma once
/// \file
/// Fixed wall particles for the solid walls of an axis-aligned tank (Adami, Hu &
/// Adams 2012, J. Comput. Phys. 231:7057; docs/physics.md): layers of particles
/// outside each solid wall, at rest, whose pressure is extrapolated from the fluid
/// every evaluation. Unlike a mirror ghost, a wall particle does not move with the
/// fluid particle next to it, so a particle that approaches the wall meets a
/// pressure gradient all the way to the wall plane (a mirror pair's kernel gradient
/// vanishes as the particle reaches the plane, where it meets its own image).
/// The same particles model rigid polygonal solids inside the tank (`add_solid`),
/// with either wall model for the tank itself.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <sphfem/core/error.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/core/polygon.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/sph/cell_list.hpp>
#include <sphfem/sph/particles.hpp>
#include <sphfem/sph/solid_motion.hpp>
#include <sphfem/sph/walls.hpp>

namespace sphfem::sph {

/// How the fluid meets the tank's solid walls.
enum class WallModel {
  mirror,          ///< mirror ghosts, regenerated every evaluation (METHOD.md §1; the paper's)
  fixed_particles  ///< fixed wall particles with the pressure extrapolated from the fluid (Adami et al. 2012)
};

/// Is edge k of `solid` (vertex k to k + 1) open to the fluid, that is not lying on
/// or beyond a solid wall of `tank` (as the base of an obstacle standing on the floor)?
template <SpaceLike S>
[[nodiscard]] bool wetted_edge(const Polygon<S>& solid, std::size_t k, const Tank<S>& tank) {
  using Scalar = typename S::Scalar;
  const auto& a = solid.vertex(k);
  const auto& b = solid.vertex(k + 1);
  for (int axis = 0; axis < S::dim; ++axis) {
    const Scalar lo = tank.box.lo[axis], hi = tank.box.hi[axis];
    const Scalar eps = (hi - lo) * Scalar(1e-9);
    if (tank.wall(axis, 0) && a[axis] <= lo + eps && b[axis] <= lo + eps) return false;
    if (tank.wall(axis, 1) && a[axis] >= hi - eps && b[axis] >= hi - eps) return false;
  }
  return true;
}

/// Fixed wall particles outside the solid walls of a `Tank`, and their state.
///
/// Layout: the fluid's lattice continued through each solid wall, `layers` deep
/// (enough to fill the kernel support of a fluid particle on the wall plane), with
/// the corners between two solid walls filled; nothing is placed beyond an open wall.
/// Along a wall the spacing is the wall's length divided into whole steps near `dx`,
/// across it `dx`; a wall particle's mass is ρ₀ times its cell volume.
///
/// State, every evaluation (`extrapolate`), from the fluid particles within the
/// support (Adami et al. 2012, eqs. 27-28, with the wall at rest):
///   p_w = (Σ_f p_f W_wf + g · Σ_f ρ_f (x_w − x_f) W_wf) / Σ_f W_wf,
/// clipped below at 0 (a wall pushes and does not pull; below −B Tait has no
/// density), ρ_w from the EOS's inverse. The velocity is the kernel average of the
/// fluid's with its components normal to the wall(s) reversed, as a mirror ghost's
/// are, in the continuity equation (with the normal components set to the wall's
/// zero instead, an approaching particle meets half the compression and the bottom
/// layer settles onto the floor again: docs/physics.md); the viscous and XSPH terms
/// see the wall's condition (`shear_velocity`: for a no-slip wall 2U_w − v).
/// A wall particle with no fluid in its support has p = 0, ρ = ρ₀, v = 0.
///
/// Solids (`add_solid`, 2-D): the sites of the same lattice inside a polygon and
/// closer than `layers · dx` to its wetted boundary (`wetted_edge`: the edges not
/// lying on a solid tank wall); a solid's particle reverses the fluid velocity's
/// component along the direction to its nearest wetted boundary point (convex and
/// concave corners alike), and is otherwise a wall particle as above.
template <SpaceLike S>
class WallParticles {
 public:
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  static constexpr int dim = S::dim;

  /// Places the particles for `tank` (validated) at fluid spacing `dx` (> 0, m) and
  /// `layers` deep (>= 1). Throws `std::invalid_argument` on bad values.
  void build(const Tank<S>& tank, Scalar dx, int layers, Scalar rho0) {
    const char* where = "sph::WallParticles";
    tank.validate();
    require_positive(dx, where, "dx");
    require(layers >= 1, where, "layers", "be >= 1", layers);
    require_positive(rho0, where, "rho0");
    x_.clear(), mask_.clear(), m_.clear(), normal_.clear(), owner_.clear(), solid_v_.clear(), solid_a_.clear();
    solid_d_.clear(), no_slip_.clear();
    solids_ = 0;
    tank_ = tank;
    const Vector lo = tank.box.lo, hi = tank.box.hi;
    std::array<Index, dim> count{};
    std::array<Scalar, dim> step{};
    for (int k = 0; k < dim; ++k) {
      count[k] = std::max<Index>(1, static_cast<Index>(std::llround((hi[k] - lo[k]) / dx)));
      step[k] = (hi[k] - lo[k]) / static_cast<Scalar>(count[k]);
    }
    // Index i on axis k: i < 0 below the lower wall, 0 <= i < count inside, i >= count
    // above the upper wall (outside: spacing dx). Only multi-indices outside the box
    // along at least one axis, and outside only through solid walls, are kept; along
    // the last axis the inside range is skipped when every other axis is inside.
    std::array<Index, dim> i;
    for (int k = 0; k < dim; ++k) i[k] = -layers;
    // Along a periodic axis the rows run on through the ends at the inside spacing
    // (a floor continues across them), and nothing is kept beyond an end alone.
    const auto periodic = [&](int k) { return tank.periodic[static_cast<std::size_t>(k)]; };
    const auto coord = [&](int k, Index ik) -> Scalar {
      if (periodic(k)) return lo[k] + (static_cast<Scalar>(ik) + Scalar(0.5)) * step[k];
      if (ik < 0) return lo[k] + (static_cast<Scalar>(ik) + Scalar(0.5)) * dx;
      if (ik >= count[k]) return hi[k] + (static_cast<Scalar>(ik - count[k]) + Scalar(0.5)) * dx;
      return lo[k] + (static_cast<Scalar>(ik) + Scalar(0.5)) * step[k];
    };
    while (true) {
      std::uint32_t mask = 0;
      bool keep = true;
      Scalar volume = 1;
      for (int k = 0; k < dim; ++k) {
        if (periodic(k)) {
          volume *= step[k];
          continue;
        }
        const bool below = i[k] < 0, above = i[k] >= count[k];
        if (below) keep &= tank.wall(k, 0), mask |= 1u << (2 * k);
        if (above) keep &= tank.wall(k, 1), mask |= 1u << (2 * k + 1);
        volume *= below || above ? dx : step[k];
      }
      if (keep && mask != 0) {
        Vector p;
        for (int k = 0; k < dim; ++k) p[k] = coord(k, i[k]);
        x_.push_back(p);
        mask_.push_back(mask);
        m_.push_back(rho0 * volume);
        normal_.push_back(Vector::Zero());
        owner_.push_back(-1);
      }
      // Next multi-index, the last axis fastest.
      int k = dim - 1;
      for (; k >= 0; --k) {
        bool others_inside = true;
        for (int o = 0; o < k; ++o) others_inside &= i[o] >= 0 && i[o] < count[o];
        ++i[k];
        if (k == dim - 1 && others_inside && i[k] == 0) i[k] = count[k];  // skip the inside
        if (i[k] < count[k] + layers) break;
        i[k] = -layers;
      }
      if (k < 0) break;
      // A higher axis moved: the last axis restarts below, with the skip applied on the way.
    }
    const std::size_t n = x_.size();
    rho_.assign(n, rho0), p_.assign(n, Scalar(0)), v_.assign(n, Vector::Zero()), v_shear_.assign(n, Vector::Zero());
    x0_ = x_;
  }

  /// Adds the particles of the rigid solid `solid` (validated, 2-D) inside `tank`:
  /// the sites `tank.box.lo + (k + 1/2) dx` of the fluid's lattice inside the
  /// polygon or on its boundary (`Polygon::covers`) and closer than `layers · dx` (>= 1 layer) to its wetted boundary
  /// (`wetted_edge`), mass ρ₀ dx^D; sites beyond a solid tank wall are left out.
  /// Water filling the other sites of the same lattice (`remove_in_solids` with
  /// clearance 0) meets the solid at the fluid's own spacing, at rest in equilibrium;
  /// a boundary fitted to a slope would leave gaps of up to dx between it and a
  /// lattice of fluid (docs/physics.md). With `mirror_images` (the tank's walls are mirror walls) each
  /// site closer than `radius` (m) to a solid tank wall also gets its images across
  /// that wall (and across both walls at a corner), so that a solid standing on a
  /// mirror wall has its image below it as the fluid has. A `no_slip` solid reverses
  /// the whole fluid velocity relative to it, not only the normal component (Adami
  /// et al. 2012, eq. 23). Throws
  /// `std::invalid_argument` on bad values.
  void add_solid(const Polygon<S>& solid, const Tank<S>& tank, Scalar dx, int layers, Scalar rho0, bool mirror_images,
                 Scalar radius, bool no_slip = false) {
    const char* where = "sph::WallParticles::add_solid";
    solid.validate(where, "solid");  // refuses a 3-D space
    tank_ = tank;
    if constexpr (dim == 2) add_polygon(solid, tank, dx, layers, rho0, mirror_images, radius);
    ++solids_;
    x0_ = x_;
    const std::size_t count = static_cast<std::size_t>(solids_);
    solid_v_.resize(count, Vector::Zero()), solid_a_.resize(count, Vector::Zero()), solid_d_.resize(count, Vector::Zero());
    no_slip_.push_back(no_slip);
  }

  /// Places the particles of each moving solid k (`motions[k]`, one per solid added,
  /// or none at all) at its offset at time t (s), mirrored for its images, and keeps
  /// its velocity and acceleration for `extrapolate`.
  void move_solids(const std::vector<SolidMotion<S>>& motions, double t) {
    if (motions.empty()) return;
    std::vector<Vector>& d = solid_d_;
    for (std::size_t k = 0; k < motions.size(); ++k) {
      d[k] = motions[k].offset(t);
      solid_v_[k] = motions[k].velocity(t);
      solid_a_[k] = motions[k].acceleration(t);
    }
    const Index n = size();
    for (Index w = 0; w < n; ++w) {
      const std::size_t u = static_cast<std::size_t>(w);
      if (owner_[u] < 0 || motions[static_cast<std::size_t>(owner_[u])].none()) continue;
      x_[u] = x0_[u] + tank_.reflected_velocity(d[static_cast<std::size_t>(owner_[u])], mask_[u]);
    }
  }

 private:
  void add_polygon(const Polygon<S>& solid, const Tank<S>& tank, Scalar dx, int layers, Scalar rho0, bool mirror_images,
                   Scalar radius) {
    const char* where = "sph::WallParticles::add_solid";
    tank.validate();
    require_positive(dx, where, "dx");
    require(layers >= 1, where, "layers", "be >= 1", layers);
    require_positive(rho0, where, "rho0");
    require_non_negative(radius, where, "radius");
    const Vector lo = tank.box.lo, hi = tank.box.hi;
    const Box<S> b = solid.bounds();
    std::array<Index, dim> first{}, count{};
    for (int k = 0; k < dim; ++k) {
      first[k] = static_cast<Index>(std::floor((b.lo[k] - lo[k]) / dx));
      count[k] = static_cast<Index>(std::ceil((b.hi[k] - lo[k]) / dx)) - first[k] + 1;
    }
    const Scalar mass = rho0 * dx * dx, depth = static_cast<Scalar>(layers) * dx;
    const auto wet = [&](std::size_t e) { return wetted_edge(solid, e, tank); };
    for (Index q = 0; q < count[0] * count[1]; ++q) {
      const Vector p(lo[0] + (static_cast<Scalar>(first[0] + q % count[0]) + Scalar(0.5)) * dx,
                     lo[1] + (static_cast<Scalar>(first[1] + q / count[0]) + Scalar(0.5)) * dx);
      bool beyond = false;
      for (int k = 0; k < dim; ++k) beyond |= (p[k] < lo[k] && tank.wall(k, 0)) || (p[k] > hi[k] && tank.wall(k, 1));
      if (beyond || !solid.covers(p)) continue;
      const Vector near = solid.nearest_if(p, wet);
      const Scalar d = (p - near).norm();
      if (d >= depth) continue;
      const Vector n = d > dx * Scalar(1e-9) ? Vector((p - near) / d) : inward_normal(solid, p, wet);
      push_site(p, 0, n, mass);
      if (mirror_images) push_images(p, n, mass, tank, radius);
    }
    const std::size_t all = x_.size();
    rho_.resize(all, rho0), p_.resize(all, Scalar(0)), v_.resize(all, Vector::Zero()), v_shear_.resize(all, Vector::Zero());
  }

 public:
  /// Number of wall particles.
  [[nodiscard]] Index size() const { return static_cast<Index>(x_.size()); }
  /// Position of wall particle k, m (fixed).
  [[nodiscard]] const Vector& position(Index k) const { return x_[static_cast<std::size_t>(k)]; }
  /// Tank walls that particle k lies beyond (bit 2a: lower wall of axis a, bit 2a+1: upper).
  [[nodiscard]] std::uint32_t mask(Index k) const { return mask_[static_cast<std::size_t>(k)]; }
  /// Unit vector from a solid's particle k to its nearest boundary point, reversed
  /// (pointing into the solid); zero for the tank's own wall particles.
  [[nodiscard]] const Vector& normal(Index k) const { return normal_[static_cast<std::size_t>(k)]; }
  /// The solid particle k belongs to, in the order of `add_solid` (-1: the tank's).
  [[nodiscard]] int owner(Index k) const { return owner_[static_cast<std::size_t>(k)]; }
  /// Number of solids added.
  [[nodiscard]] int solid_count() const { return solids_; }
  /// Each solid's offset from where it was built at the last `move_solids`, m (zero
  /// for a solid at rest).
  [[nodiscard]] const std::vector<Vector>& solid_offsets() const { return solid_d_; }
  /// Each solid's velocity at the last `move_solids`, m/s.
  [[nodiscard]] const std::vector<Vector>& solid_velocities() const { return solid_v_; }
  /// Mass of wall particle k, kg (2-D: kg/m).
  [[nodiscard]] Scalar mass(Index k) const { return m_[static_cast<std::size_t>(k)]; }
  /// Density of the last `extrapolate`, kg/m³.
  [[nodiscard]] Scalar density(Index k) const { return rho_[static_cast<std::size_t>(k)]; }
  /// Pressure of the last `extrapolate`, Pa (>= 0).
  [[nodiscard]] Scalar pressure(Index k) const { return p_[static_cast<std::size_t>(k)]; }
  /// Velocity of the last `extrapolate` in the continuity equation, m/s.
  [[nodiscard]] const Vector& velocity(Index k) const { return v_[static_cast<std::size_t>(k)]; }
  /// Velocity of the last `extrapolate` in the viscous and XSPH terms (with a
  /// no-slip tank wall or solid: the fluid's reversed relative to the wall), m/s.
  [[nodiscard]] const Vector& shear_velocity(Index k) const { return v_shear_[static_cast<std::size_t>(k)]; }

  /// The state of every wall particle from `particles` binned in `cells` (built
  /// from their current positions, cell edge >= the support `radius`), with the
  /// kernel bound to h (`bound.value(r)`), the EOS in the form the fluid's loops use
  /// for each pair (`pressure_of.pressure(ρ)`: `visit_eos` of the bound EOS), the
  /// EOS itself for the inverse (`eos.density(p)`, `eos.rho0`) and gravity `g`
  /// (m/s²). In parallel over wall particles; each is independent.
  template <class Bound, class Pressure, class Eos>
  void extrapolate(const CellList<S>& cells, const Particles<S>& particles, const Bound& bound,
                   const Pressure& pressure_of, const Eos& eos, const Vector& g, Scalar radius) {
    const auto x = particles.x();
    const auto v = particles.v();
    const auto rho = particles.rho();
    const Scalar r2max = radius * radius;
    const Index n = size();
    const Vector lo = tank_.box.lo, hi = tank_.box.hi;
    SPHFEM_OMP_FOR
    for (Index k = 0; k < n; ++k) {
      const std::size_t u = static_cast<std::size_t>(k);
      const Vector xw = x_[u];
      Scalar sw = 0, sp = 0;
      Vector sr = Vector::Zero(), sv = Vector::Zero();
      // The fluid's images across periodic ends too: shifts of 0 or ±length per
      // periodic axis, where the particle is within the support of that end.
      std::array<int, dim> options{};
      int combos = 1;
      for (int a = 0; a < dim; ++a) {
        if (!tank_.periodic[static_cast<std::size_t>(a)]) continue;
        options[a] = xw[a] < lo[a] + radius ? -1 : xw[a] > hi[a] - radius ? 1 : 0;
        combos *= options[a] ? 2 : 1;
      }
      for (int c = 0; c < combos; ++c) {
        // Images at x_j + shift: seen from xs = xw - shift.
        Vector xs = xw;
        for (int a = 0, bit = 0; a < dim; ++a)
          if (options[a] && ((c >> bit++) & 1)) xs[a] += static_cast<Scalar>(-options[a]) * (hi[a] - lo[a]);
        cells.for_each_candidate(xs, [&](Index j) {
          const Vector r = xs - x.col(j);
          const Scalar r2 = r.squaredNorm();
          if (r2 >= r2max) return;
          const Scalar w = bound.value(std::sqrt(r2));
          sw += w;
          sp += static_cast<Scalar>(pressure_of.pressure(rho[j])) * w;
          sr += (rho[j] * w) * r;
          sv += w * v.col(j);
        });
      }
      if (sw > Scalar(0)) {
        // A solid's own motion (zero for the tank's particles and a solid at rest):
        // the wall's acceleration enters the extrapolated pressure (Adami et al. eq. 27),
        // and the velocity relative to the wall is what is reversed.
        const bool solid = owner_[u] >= 0;
        const Vector vs = solid ? tank_.reflected_velocity(solid_v_[static_cast<std::size_t>(owner_[u])], mask_[u]) : Vector::Zero();
        const Vector gw =
            solid ? Vector(g - tank_.reflected_velocity(solid_a_[static_cast<std::size_t>(owner_[u])], mask_[u])) : g;
        p_[u] = std::max(Scalar(0), (sp + gw.dot(sr)) / sw);
        rho_[u] = static_cast<Scalar>(eos.density(p_[u]));
        const Vector vr = sv / sw - vs;
        const Vector& nw = normal_[u];
        // The continuity equation sees the normal part reversed (the wall's plane moves
        // with the solid only); the viscous and XSPH terms see the wall's condition.
        Vector vw = vr;
        if (!nw.isZero()) vw -= (2 * vw.dot(nw)) * nw;
        v_[u] = tank_.reflected_velocity(vw, mask_[u]) + vs;
        const Vector vn = solid && no_slip_[static_cast<std::size_t>(owner_[u])] ? Vector(-vr) : vw;
        v_shear_[u] = tank_.ghost_velocity(vn, mask_[u]) + vs;
      } else {
        p_[u] = 0, rho_[u] = static_cast<Scalar>(eos.rho0), v_[u] = v_shear_[u] = Vector::Zero();
      }
    }
  }

  /// Writes or reads (`Ar::loading`, sphfem/io/checkpoint.hpp) what the steps change:
  /// the positions and motions of the solids' particles and every particle's state of
  /// the last evaluation (density, pressure, velocities). The layout comes from the
  /// scene: read into particles built from the same one.
  template <class Ar>
  void serialize(Ar& ar) {
    ar(x_, solid_v_, solid_a_, solid_d_, rho_, p_, v_, v_shear_);
  }

 private:
  void push_site(const Vector& p, std::uint32_t mask, const Vector& n, Scalar mass) {
    x_.push_back(p), mask_.push_back(mask), normal_.push_back(n), m_.push_back(mass), owner_.push_back(solids_);
  }

  /// The inward unit normal of the wetted edge of `solid` nearest to p (for a site
  /// on the boundary, where the direction to the nearest point is undefined).
  template <class Wet>
  static Vector inward_normal(const Polygon<S>& solid, const Vector& p, const Wet& wet) {
    const Scalar orientation = solid.signed_area() > 0 ? Scalar(1) : Scalar(-1);
    Scalar best = std::numeric_limits<Scalar>::infinity();
    Vector n = Vector::Zero();
    for (std::size_t e = 0; e < solid.size(); ++e) {
      if (!wet(e)) continue;
      const Vector a = solid.vertex(e), d = solid.vertex(e + 1) - a;
      const Scalar t = std::clamp((p - a).dot(d) / d.squaredNorm(), Scalar(0), Scalar(1));
      const Scalar dist = (p - a - t * d).norm();
      if (dist < best) best = dist, n = orientation * Vector(-d[1], d[0]).normalized();
    }
    return n;
  }

  /// The images of site p (normal n) across the solid walls of `tank` within
  /// `radius`, one choice per axis.
  void push_images(const Vector& p, const Vector& n, Scalar mass, const Tank<S>& tank, Scalar radius) {
    std::array<int, dim> options{};
    int combos = 1;
    for (int k = 0; k < dim; ++k) {
      const bool near_lo = tank.wall(k, 0) && p[k] - tank.box.lo[k] < radius;
      const bool near_hi = tank.wall(k, 1) && tank.box.hi[k] - p[k] < radius;
      options[k] = near_lo ? 1 : near_hi ? 2 : 0;
      combos *= options[k] ? 2 : 1;
    }
    for (int c = 1; c < combos; ++c) {
      Vector image = p, image_n = n;
      std::uint32_t mask = 0;
      int bit = 0;
      for (int k = 0; k < dim; ++k) {
        if (!options[k]) continue;
        if (!((c >> bit++) & 1)) continue;
        image[k] = options[k] == 1 ? 2 * tank.box.lo[k] - p[k] : 2 * tank.box.hi[k] - p[k];
        image_n[k] = -n[k];
        mask |= 1u << (2 * k + (options[k] - 1));
      }
      push_site(image, mask, image_n, mass);
    }
  }

  std::vector<Vector> x_, normal_;
  std::vector<std::uint32_t> mask_;
  std::vector<int> owner_;  // the solid of each particle (-1: the tank's)
  int solids_ = 0;          // solids added
  std::vector<Vector> x0_;  // positions as built (a moving solid's offset is added to them)
  std::vector<Vector> solid_v_, solid_a_, solid_d_;  // each solid's velocity, acceleration and offset now
  std::vector<bool> no_slip_;                        // per solid
  Tank<S> tank_;                                     // of the last `build` or `add_solid`
  std::vector<Scalar> m_, rho_, p_;
  std::vector<Vector> v_, v_shear_;
};

/// Keeps particles out of rigid solids: a particle found deeper than `skin` (>= 0,
/// m) inside one of `solids` after a drift is mirrored across the nearest wetted
/// boundary point (`wetted_edge` in `tank`) and its velocity component into the
/// solid reversed (the free-slip wall acting on a point, as `reflect_into_tank` does
/// for the tank). The skin is there because a solid's particles sit on the fluid's
/// lattice: where an edge runs between sites, water on that lattice starts up to dx/2
/// inside the staircase the wall particles form, and only a particle past the wall
/// particles' first layer has passed the wall. `bounds[k]` is `solids[k].bounds()`.
/// Returns the number of particles put back among the first `counted` (all where
/// `counted` < 0): a rank of a distributed fluid counts its own, not its halo copies.
template <SpaceLike S>
Index reflect_out_of_solids(const std::vector<Polygon<S>>& solids, const std::vector<Box<S>>& bounds,
                            const Tank<S>& tank, typename S::Scalar skin, Particles<S>& particles,
                            const std::vector<typename S::Vector>& offsets = {},
                            const std::vector<typename S::Vector>& velocities = {}, Index counted = -1) {
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  auto x = particles.x();
  auto v = particles.v();
  Index hits = 0;
  const Index n = particles.size();
  const std::size_t count = solids.size();
  SPHFEM_PRAGMA(omp parallel for schedule(static) reduction(+ : hits))
  for (Index i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < count; ++k) {
      // In the solid's own frame (as built).
      const Vector xi = offsets.empty() ? Vector(x.col(i)) : Vector(x.col(i) - offsets[k]);
      if (!bounds[k].contains(xi) || !solids[k].contains(xi)) continue;
      const Polygon<S>& solid = solids[k];
      const Vector q = solid.nearest_if(xi, [&](std::size_t e) { return wetted_edge(solid, e, tank); });
      const Vector out = q - xi;  // towards the fluid
      const Scalar d = out.norm();
      if (d <= skin) break;
      x.col(i) += 2 * out;
      if (d > Scalar(0)) {
        const Vector nrm = out / d;
        const Vector vs = velocities.empty() ? Vector::Zero() : velocities[k];
        const Scalar vn = (v.col(i) - vs).dot(nrm);
        if (vn < 0) v.col(i) -= (2 * vn) * nrm;
      }
      if (counted < 0 || i < counted) ++hits;
      break;
    }
  }
  return hits;
}

/// The index of the first particle inside one of `solids` deeper than `skin` (>= 0,
/// m; see `reflect_out_of_solids`) from its boundary, or -1.
template <SpaceLike S>
[[nodiscard]] Index first_inside(const std::vector<Polygon<S>>& solids, const Particles<S>& particles,
                                 typename S::Scalar skin = 0) {
  const auto x = particles.x();
  for (Index i = 0; i < particles.size(); ++i)
    for (const Polygon<S>& s : solids)
      if (s.contains(x.col(i)) && s.boundary_distance(x.col(i)) > skin) return i;
  return -1;
}

}  // namespace sphfem::sph
