#pragma once
/// \file
/// Fixed wall particles for the solid walls of an axis-aligned tank (Adami, Hu &
/// Adams 2012, J. Comput. Phys. 231:7057; docs/physics.md): layers of particles
/// outside each solid wall, at rest, whose pressure is extrapolated from the fluid
/// every evaluation. Unlike a mirror ghost, a wall particle does not move with the
/// fluid particle next to it, so a particle that approaches the wall meets a
/// pressure gradient all the way to the wall plane (a mirror pair's kernel gradient
/// vanishes as the particle reaches the plane, where it meets its own image).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <sphfem/core/error.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/sph/cell_list.hpp>
#include <sphfem/sph/particles.hpp>
#include <sphfem/sph/walls.hpp>

namespace sphfem::sph {

/// How the fluid meets the tank's solid walls.
enum class WallModel {
  mirror,          ///< mirror ghosts, regenerated every evaluation (METHOD.md §1; the paper's)
  fixed_particles  ///< fixed wall particles with the pressure extrapolated from the fluid (Adami et al. 2012)
};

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
/// are: the continuity and viscous terms see a free-slip wall (with the normal
/// components set to the wall's zero instead, an approaching particle meets half the
/// compression and the bottom layer settles onto the floor again: docs/physics.md).
/// A wall particle with no fluid in its support has p = 0, ρ = ρ₀, v = 0.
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
    x_.clear(), mask_.clear(), m_.clear();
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
    const auto coord = [&](int k, Index ik) -> Scalar {
      if (ik < 0) return lo[k] + (static_cast<Scalar>(ik) + Scalar(0.5)) * dx;
      if (ik >= count[k]) return hi[k] + (static_cast<Scalar>(ik - count[k]) + Scalar(0.5)) * dx;
      return lo[k] + (static_cast<Scalar>(ik) + Scalar(0.5)) * step[k];
    };
    while (true) {
      std::uint32_t mask = 0;
      bool keep = true;
      Scalar volume = 1;
      for (int k = 0; k < dim; ++k) {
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
    rho_.assign(n, rho0), p_.assign(n, Scalar(0)), v_.assign(n, Vector::Zero());
  }

  /// Number of wall particles.
  [[nodiscard]] Index size() const { return static_cast<Index>(x_.size()); }
  /// Position of wall particle k, m (fixed).
  [[nodiscard]] const Vector& position(Index k) const { return x_[static_cast<std::size_t>(k)]; }
  /// Walls that particle k lies beyond (bit 2a: lower wall of axis a, bit 2a+1: upper).
  [[nodiscard]] std::uint32_t mask(Index k) const { return mask_[static_cast<std::size_t>(k)]; }
  /// Mass of wall particle k, kg (2-D: kg/m).
  [[nodiscard]] Scalar mass(Index k) const { return m_[static_cast<std::size_t>(k)]; }
  /// Density of the last `extrapolate`, kg/m³.
  [[nodiscard]] Scalar density(Index k) const { return rho_[static_cast<std::size_t>(k)]; }
  /// Pressure of the last `extrapolate`, Pa (>= 0).
  [[nodiscard]] Scalar pressure(Index k) const { return p_[static_cast<std::size_t>(k)]; }
  /// Velocity of the last `extrapolate`, m/s.
  [[nodiscard]] const Vector& velocity(Index k) const { return v_[static_cast<std::size_t>(k)]; }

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
    SPHFEM_OMP_FOR
    for (Index k = 0; k < n; ++k) {
      const std::size_t u = static_cast<std::size_t>(k);
      const Vector xw = x_[u];
      Scalar sw = 0, sp = 0;
      Vector sr = Vector::Zero(), sv = Vector::Zero();
      cells.for_each_candidate(xw, [&](Index j) {
        const Vector r = xw - x.col(j);
        const Scalar r2 = r.squaredNorm();
        if (r2 >= r2max) return;
        const Scalar w = bound.value(std::sqrt(r2));
        sw += w;
        sp += static_cast<Scalar>(pressure_of.pressure(rho[j])) * w;
        sr += (rho[j] * w) * r;
        sv += w * v.col(j);
      });
      if (sw > Scalar(0)) {
        p_[u] = std::max(Scalar(0), (sp + g.dot(sr)) / sw);
        rho_[u] = static_cast<Scalar>(eos.density(p_[u]));
        Vector vw = sv / sw;
        for (int a = 0; a < dim; ++a)
          if (mask_[u] & (3u << (2 * a))) vw[a] = -vw[a];
        v_[u] = vw;
      } else {
        p_[u] = 0, rho_[u] = static_cast<Scalar>(eos.rho0), v_[u] = Vector::Zero();
      }
    }
  }

 private:
  std::vector<Vector> x_;
  std::vector<std::uint32_t> mask_;
  std::vector<Scalar> m_, rho_, p_;
  std::vector<Vector> v_;
};

}  // namespace sphfem::sph
