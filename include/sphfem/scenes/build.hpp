#pragma once
/// \file
/// Builders from a `Scene` (scene.hpp) to the library's objects: the SPH tank,
/// fluid parameters and water particles, and one FEM structure holding every
/// plate (disjoint structured meshes joined through the general node/element
/// input), with its clamps, material, gravity load, tip nodes and Rayleigh
/// coefficients from ζ. No file format and no policy choice here: the caller
/// picks the kernel, EOS, element, integrator and damping types.
///
/// Every builder expects a scene that passed `validate` and throws
/// `std::invalid_argument` (path = the scene's JSON pointer) on what `validate`
/// cannot know (e.g. a structure without plates, see `plate_mesh`).

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <sphfem/core/box.hpp>
#include <sphfem/core/error.hpp>
#include <sphfem/core/polygon.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/fem/constraints.hpp>
#include <sphfem/fem/damping.hpp>
#include <sphfem/fem/damping/rayleigh.hpp>
#include <sphfem/fem/material.hpp>
#include <sphfem/fem/mesh.hpp>
#include <sphfem/fem/structure.hpp>
#include <sphfem/scenes/elements.hpp>
#include <sphfem/scenes/paper.hpp>
#include <sphfem/scenes/scene.hpp>
#include <sphfem/sph/fluid.hpp>
#include <sphfem/sph/setup.hpp>
#include <sphfem/sph/walls.hpp>

namespace sphfem::scenes {

/// The scene's tank as an SPH tank `[0, width] × [0, height]`: its solid walls,
/// which of them are no-slip and at what speed they slide, and a periodic x.
template <SpaceLike S>
  requires(S::dim == 2)
[[nodiscard]] sph::Tank<S> tank(const Scene& s) {
  using V = typename S::Vector;
  const Tank& k = s.tank;
  sph::Tank<S> t{.box = Box<S>{V(0, 0), V(k.width, k.height)}};
  t.walls = {k.walls.left, k.walls.right, k.walls.bottom, k.walls.top};
  t.no_slip = {k.no_slip.left, k.no_slip.right, k.no_slip.bottom, k.no_slip.top};
  const auto speed = [&](Edge e) { return k.wall_speed[static_cast<std::size_t>(e)]; };
  t.wall_velocity = {V(0, speed(Edge::left)), V(0, speed(Edge::right)), V(speed(Edge::bottom), 0), V(speed(Edge::top), 0)};
  t.periodic = {k.periodic_x, false};
  return t;
}

/// 3-D: the scene's box tank `[0, width] × [0, depth] × [0, height]` (z up) with its
/// free-slip solid walls.
template <SpaceLike S>
  requires(S::dim == 3)
[[nodiscard]] sph::Tank<S> tank(const Scene& s) {
  using V = typename S::Vector;
  const Tank& k = s.tank;
  sph::Tank<S> t{.box = Box<S>{V(0, 0, 0), V(k.width, k.depth, k.height)}};
  t.walls = {k.walls.left, k.walls.right, k.walls.front, k.walls.back, k.walls.bottom, k.walls.top};
  return t;
}

/// 3-D: the section point `(x, y)` at depth `d` as a point of the library's space
/// `(x, d, y)`, m (z up).
template <SpaceLike S>
  requires(S::dim == 3)
[[nodiscard]] typename S::Vector point_3d(double x, double y, double d) {
  using Scalar = typename S::Scalar;
  return typename S::Vector(static_cast<Scalar>(x), static_cast<Scalar>(d), static_cast<Scalar>(y));
}

/// The scene's solids as polygons.
template <SpaceLike S>
  requires(S::dim == 2)
[[nodiscard]] std::vector<Polygon<S>> solids(const Scene& s) {
  std::vector<Polygon<S>> out;
  for (const Solid& solid : s.solids) out.push_back(detail::polygon<S>(solid));
  return out;
}

/// The solids' motions: none when no solid moves, else one per solid.
template <SpaceLike S>
  requires(S::dim == 2)
[[nodiscard]] std::vector<sph::SolidMotion<S>> motions(const Scene& s) {
  using V = typename S::Vector;
  std::vector<sph::SolidMotion<S>> out;
  bool any = false;
  for (const Solid& solid : s.solids) any = any || solid.moves();
  if (!any) return out;
  for (const Solid& solid : s.solids) {
    sph::SolidMotion<S> m{.times = solid.times, .amplitude = V(solid.amplitude[0], solid.amplitude[1]), .omega = solid.omega,
                          .phase = solid.phase};
    for (const Point& d : solid.offsets) m.offsets.push_back(V(d[0], d[1]));
    out.push_back(std::move(m));
  }
  return out;
}

/// Each solid's no-slip flag, in order.
[[nodiscard]] inline std::vector<bool> solid_no_slip(const Scene& s) {
  std::vector<bool> out;
  for (const Solid& solid : s.solids) out.push_back(solid.no_slip);
  return out;
}

/// The body acceleration in the tank's frame at time t (s), m/s²: `g − a(t)` with
/// `a(t) = −A ω² sin(ω t + φ)` the tank's acceleration (`Tank::motion_*`); `g` for a
/// tank at rest.
template <SpaceLike S>
  requires(S::dim == 2)
[[nodiscard]] typename S::Vector frame_gravity(const Scene& s, double t) {
  using V = typename S::Vector;
  using Scalar = typename S::Scalar;
  const Tank& k = s.tank;
  const double f = k.moves() ? k.motion_omega * k.motion_omega * std::sin(k.motion_omega * t + k.motion_phase) : 0.0;
  return V(static_cast<Scalar>(s.gravity[0] + f * k.motion_amplitude[0]), static_cast<Scalar>(s.gravity[1] + f * k.motion_amplitude[1]));
}

/// 3-D: gravity, m/s² (a 3-D tank does not move: `validate`).
template <SpaceLike S>
  requires(S::dim == 3)
[[nodiscard]] typename S::Vector frame_gravity(const Scene& s, double) {
  return point_3d<S>(s.gravity[0], s.gravity[1], s.gravity_depth);
}

/// 3-D fluid parameters: h = h_over_dx · dx, gravity, the box tank, the CFL number
/// (mirror walls: the only wall model of a 3-D scene).
template <SpaceLike S>
  requires(S::dim == 3)
[[nodiscard]] sph::FluidParams<S> fluid_params(const Scene& s) {
  return {.h = s.numerics.h_over_dx * s.dx, .dx = s.dx, .gravity = frame_gravity<S>(s, 0.0), .tank = tank<S>(s),
          .cfl = s.numerics.cfl};
}

/// Fluid parameters: h = h_over_dx · dx, gravity (in the tank's frame at t = 0),
/// tank, CFL number, wall model, solids, their motions and wall conditions.
template <SpaceLike S>
  requires(S::dim == 2)
[[nodiscard]] sph::FluidParams<S> fluid_params(const Scene& s) {
  return {.h = s.numerics.h_over_dx * s.dx, .dx = s.dx, .gravity = frame_gravity<S>(s, 0.0),
          .tank = tank<S>(s), .cfl = s.numerics.cfl,
          .wall_model = s.numerics.wall_model == WallModelType::mirror ? sph::WallModel::mirror : sph::WallModel::fixed_particles,
          .solids = solids<S>(s), .motions = motions<S>(s), .solid_no_slip = solid_no_slip(s)};
}

/// The water blocks on a lattice of spacing dx, at rest, in hydrostatic balance
/// through `eos` (an `sph::EquationOfState`). The free surface of a block is the
/// highest top of the blocks that share some x range with it (stacked blocks
/// carry the weight of those above); the pressure uses the downward part of gravity.
/// The lattice sites inside a solid are left to the solid (`sph::remove_in_solids`).
template <SpaceLike S, class Eos>
  requires(S::dim == 2)
[[nodiscard]] sph::Particles<S> water(const Scene& s, const Eos& eos) {
  using V = typename S::Vector;
  sph::Particles<S> p;
  const double g = std::max(0.0, -s.gravity[1]);
  for (const Rect& w : s.water) {
    double surface = w.y1();
    for (const Rect& o : s.water)
      if (std::min(o.x1(), w.x1()) - std::max(o.x0, w.x0) > 0 && o.y0 >= w.y0) surface = std::max(surface, o.y1());
    sph::append_water_block(p, Box<S>{V(w.x0, w.y0), V(w.x1(), w.y1())}, s.dx, eos, g, surface);
  }
  if (!s.solids.empty()) {
    // Around each solid where it stands at t = 0.
    std::vector<Polygon<S>> at_start = solids<S>(s);
    const std::vector<sph::SolidMotion<S>> m = motions<S>(s);
    for (std::size_t k = 0; k < m.size(); ++k)
      for (auto& v : at_start[k].vertices) v += m[k].offset(0.0);
    sph::remove_in_solids(p, at_start, typename S::Scalar(0));
  }
  return p;
}

/// 3-D: the water boxes on a lattice of spacing dx, at rest, in hydrostatic balance
/// (as the 2-D `water`: a box's free surface is the highest top of the boxes that
/// share some of its x and depth range and lie not below it).
template <SpaceLike S, class Eos>
  requires(S::dim == 3)
[[nodiscard]] sph::Particles<S> water(const Scene& s, const Eos& eos) {
  sph::Particles<S> p;
  const double g = std::max(0.0, -s.gravity[1]);
  for (const Rect& w : s.water) {
    double surface = w.y1();
    for (const Rect& o : s.water)
      if (std::min(o.x1(), w.x1()) - std::max(o.x0, w.x0) > 0 && std::min(o.depth1(), w.depth1()) - std::max(o.depth0, w.depth0) > 0 &&
          o.y0 >= w.y0)
        surface = std::max(surface, o.y1());
    sph::append_water_block(p, Box<S>{point_3d<S>(w.x0, w.y0, w.depth0), point_3d<S>(w.x1(), w.y1(), w.depth1())}, s.dx,
                            eos, g, surface);
  }
  return p;
}

/// Where one plate's nodes sit in the joined mesh: node `(i, j)` of its
/// `nx × ny` grid is `first + i + j (nx + 1)`; in 3-D node `(i, j, k)`, `k` along
/// the depth, is `first + i + (nx + 1)(j + (ny + 1) k)`.
struct PlateNodes {
  Index first = 0;  ///< first node
  Index nx = 1;     ///< elements along x
  Index ny = 1;     ///< elements along y (the vertical)
  Index nd = 0;     ///< 3-D: elements along the depth (0 in 2-D)
  /// Node `(i, j, k)`, `0 <= i <= nx`, `0 <= j <= ny`, `0 <= k <= nd`.
  [[nodiscard]] Index node(Index i, Index j, Index k = 0) const { return first + i + (nx + 1) * (j + (ny + 1) * k); }
};

/// Every plate of a scene as one mesh with its clamps; plate k is material group k.
template <SpaceLike S>
struct PlateMesh {
  /// Whether `E` is `PlateElements<S>` (2-D only: the alias names quads).
  template <class E>
  static constexpr bool is_plate_elements() {
    if constexpr (S::dim == 2) return std::is_same_v<E, PlateElements<S>>;
    else return false;
  }

  fem::Mesh<S> mesh;                 ///< disjoint structured meshes, one per plate
  fem::Constraints<S> constraints;   ///< the clamped sides
  std::vector<PlateNodes> plates;    ///< node numbering per plate
  std::vector<fem::StVenantKirchhoff<S>> materials;  ///< each plate's material, 1 m out of plane
  std::vector<Index> element_group;  ///< the plate of each element (`fem::Structure`'s groups)
  std::vector<ElementType> elements; ///< each plate's element

  /// The structure of every plate with element policy `E`, each plate of its own
  /// material; with `PlateElements<S>`, each of its own element too. A policy of
  /// one formulation gives every plate that one (the runner picks it only when the
  /// plates agree). Throws what `fem::Structure` throws.
  template <fem::Element E>
  [[nodiscard]] fem::Structure<S, E> structure(fem::StructureOptions options = {}) && {
    static_assert(fem::ElementTraits<E>::kinds == 1 || is_plate_elements<E>(),
                  "a policy of several formulations must list them as ElementType does (PlateElements)");
    options.group_element.clear();  // the formulations are the plates' (options may come from another structure)
    if constexpr (fem::ElementTraits<E>::kinds > 1)
      for (const ElementType t : elements) options.group_element.push_back(static_cast<int>(t));
    return {std::move(mesh), std::move(materials), std::move(element_group), std::move(constraints), std::move(options)};
  }
};

/// The nodes whose mean displacement is the tip of plate `p`: the mid-point of
/// the side opposite its first clamped side (bottom, right, top, left, then in
/// 3-D front, back order), in 3-D at mid-depth; for a plate clamped on two
/// opposite sides, its centre. One node when the grid has a node there, else the
/// two, four or eight around it.
[[nodiscard]] inline std::vector<Index> tip_nodes(const Plate& plate, const PlateNodes& n) {
  const Edges& c = plate.clamped;
  // Fractional grid position of the tip.
  double fi = 0.5 * static_cast<double>(n.nx), fj = 0.5 * static_cast<double>(n.ny), fk = 0.5 * static_cast<double>(n.nd);
  const bool both_x = c.left && c.right, both_y = c.bottom && c.top, both_d = c.front && c.back;
  if (!both_x && !both_y && !both_d) {
    if (c.bottom) fj = static_cast<double>(n.ny);
    else if (c.right) fi = 0;
    else if (c.top) fj = 0;
    else if (c.left) fi = static_cast<double>(n.nx);
    else if (c.front) fk = static_cast<double>(n.nd);
    else if (c.back) fk = 0;
  }
  std::vector<Index> out;
  const Index i0 = static_cast<Index>(std::floor(fi)), i1 = static_cast<Index>(std::ceil(fi));
  const Index j0 = static_cast<Index>(std::floor(fj)), j1 = static_cast<Index>(std::ceil(fj));
  const Index k0 = static_cast<Index>(std::floor(fk)), k1 = static_cast<Index>(std::ceil(fk));
  for (Index k : {k0, k1})
    for (Index j : {j0, j1})
      for (Index i : {i0, i1}) {
        const Index m = n.node(i, j, k);
        if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
      }
  return out;
}

/// Meshes every plate of `s` into one mesh: structured `nx × ny` quads over its
/// rectangle in 2-D, `nx × nd × ny` hexahedra over its box in 3-D (numbered as
/// `PlateNodes` says). Clamps the listed sides (3-D: faces) and, for a 3-D plate that
/// holds its depth, holds every other node along the depth axis; gives each plate its
/// material as a material group (2-D: plane strain or stress, thickness 1 m, energies
/// and forces per metre of depth; 3-D: whole), and records each plate's element
/// (`PlateMesh::structure`). Throws `std::invalid_argument` when there is no plate.
template <SpaceLike S>
[[nodiscard]] PlateMesh<S> plate_mesh(const Scene& s) {
  using detail::where;
  constexpr bool three = S::dim == 3;
  require(!s.plates.empty(), where, "/plates", "hold at least one plate to build a structure", "[]");
  std::vector<PlateNodes> nodes;
  Index n_nodes = 0;
  for (const Plate& p : s.plates) {
    nodes.push_back({.first = n_nodes, .nx = p.nx, .ny = p.ny, .nd = three ? p.nd : 0});
    n_nodes += (p.nx + 1) * (p.ny + 1) * (nodes.back().nd + 1);
  }
  typename fem::Mesh<S>::NodeMatrix x(S::dim, n_nodes);
  std::vector<typename fem::Mesh<S>::Cell> cells;
  fem::Constraints<S> c;
  std::vector<fem::StVenantKirchhoff<S>> materials;
  std::vector<Index> group;
  std::vector<ElementType> elements;
  // (extent · a) / b: the grid's node coordinates, rounded as the 2-D mesh always was.
  const auto along = [](double extent, Index a, Index b) { return extent * static_cast<double>(a) / static_cast<double>(b); };
  for (std::size_t q = 0; q < s.plates.size(); ++q) {
    const Plate& p = s.plates[q];
    const PlateNodes& n = nodes[q];
    const Rect& r = p.shape;
    const Index nd = std::max<Index>(n.nd, 1);  // element layers in depth (1: the 2-D grid)
    materials.push_back(plate_material<S>(p));
    elements.push_back(p.element);
    group.insert(group.end(), static_cast<std::size_t>(n.nx * n.ny * nd), static_cast<Index>(q));
    for (Index k = 0; k <= n.nd; ++k)
      for (Index j = 0; j <= n.ny; ++j)
        for (Index i = 0; i <= n.nx; ++i) {
          const double xi = r.x0 + along(r.width, i, n.nx), yj = r.y0 + along(r.height, j, n.ny);
          if constexpr (three) x.col(n.node(i, j, k)) = point_3d<S>(xi, yj, r.depth0 + along(r.depth, k, n.nd));
          else x.col(n.node(i, j)) = typename S::Vector(xi, yj);
        }
    for (Index j = 0; j < n.ny; ++j) {
      if constexpr (three) {
        // VTK order in the library's axes (x, depth, up): the lower face (j), then the upper.
        for (Index k = 0; k < n.nd; ++k)
          for (Index i = 0; i < n.nx; ++i)
            cells.push_back({n.node(i, j, k), n.node(i + 1, j, k), n.node(i + 1, j, k + 1), n.node(i, j, k + 1),
                             n.node(i, j + 1, k), n.node(i + 1, j + 1, k), n.node(i + 1, j + 1, k + 1),
                             n.node(i, j + 1, k + 1)});
      } else {
        for (Index i = 0; i < n.nx; ++i)
          cells.push_back({n.node(i, j), n.node(i + 1, j), n.node(i + 1, j + 1), n.node(i, j + 1)});
      }
    }
    for (Index k = 0; k <= n.nd; ++k)
      for (Index j = 0; j <= n.ny; ++j)
        for (Index i = 0; i <= n.nx; ++i) {
          const Edges& e = p.clamped;
          const bool clamped = (e.bottom && j == 0) || (e.top && j == n.ny) || (e.left && i == 0) ||
                               (e.right && i == n.nx) || (three && ((e.front && k == 0) || (e.back && k == n.nd)));
          if (clamped) c.clamp(n.node(i, j, k));
          else if (three && p.hold_depth) c.fix(n.node(i, j, k), 1);
        }
  }
  return {fem::Mesh<S>(std::move(x), std::move(cells)), std::move(c), std::move(nodes), std::move(materials),
          std::move(group), std::move(elements)};
}

/// Rayleigh coefficients of a plate's damping: given directly, or from ζ on modes
/// i, j with the natural angular frequencies `omega` (rad/s, lowest first; needs
/// at least max(i, j) of them) by `fem::rayleigh_from_ratio`. Zero for `none`.
/// Throws `std::invalid_argument` naming `/plates/<plate>/damping/modes` when too
/// few frequencies are given.
[[nodiscard]] inline fem::RayleighCoefficients rayleigh_coefficients(const Damping& d, const Eigen::VectorXd& omega,
                                                                     std::size_t plate = 0) {
  switch (d.type) {
    case DampingType::none: return {};
    case DampingType::rayleigh: return {d.alpha0, d.alpha1};
    case DampingType::zeta: break;
  }
  const int need = std::max(d.mode_i, d.mode_j);
  require(omega.size() >= need, detail::where, sphfem::detail::cat("/plates/", plate, "/damping/modes"),
          sphfem::detail::cat("name modes the structure has (", omega.size(), " computed)"), need);
  return fem::rayleigh_from_ratio(d.zeta, omega[d.mode_i - 1], omega[d.mode_j - 1]);
}

/// The rigid obstacles of the plates' nodes (`fem::Structure::set_walls`): the
/// tank's solid walls and, in 2-D, every rigid solid at rest (a moving solid, such
/// as a gate being lifted, is not an obstacle to the structure).
template <SpaceLike S>
[[nodiscard]] fem::RigidWalls<S> structure_walls(const Scene& s) {
  const sph::Tank<S> t = tank<S>(s);
  fem::RigidWalls<S> w{.box = t.box, .walls = t.walls};
  if constexpr (S::dim == 2)
    for (const Solid& solid : s.solids)
      if (!solid.moves()) w.solids.push_back(detail::polygon<S>(solid));
  return w;
}

/// The Rayleigh coefficients of every plate's damping, plate k first to last. A
/// ratio ζ is fitted to the plate's own modes, clamped as in the scene: those of
/// `whole` (the scene's structure, element `E`) for a single plate, else of the
/// plate meshed alone (the modes of several plates together interleave).
/// Throws what `rayleigh_coefficients` throws.
template <SpaceLike S, fem::Element E>
[[nodiscard]] std::vector<fem::RayleighCoefficients> plate_rayleigh(const Scene& s, const fem::Structure<S, E>& whole) {
  auto modes = [](const fem::Structure<S, E>& st, const Damping& d) {
    const Index k = std::min<Index>(std::max(d.mode_i, d.mode_j), st.num_free());
    return Eigen::VectorXd(st.natural_frequencies(k).template cast<double>());
  };
  std::vector<fem::RayleighCoefficients> out;
  for (std::size_t k = 0; k < s.plates.size(); ++k) {
    const Damping& d = s.plates[k].damping;
    if (d.type != DampingType::zeta) {
      out.push_back(rayleigh_coefficients(d, Eigen::VectorXd(), k));
      continue;
    }
    if (s.plates.size() == 1) {
      out.push_back(rayleigh_coefficients(d, modes(whole, d), k));
      continue;
    }
    Scene one = s;
    one.plates = {s.plates[k]};
    const fem::Structure<S, E> alone = plate_mesh<S>(one).template structure<E>(whole.options());
    out.push_back(rayleigh_coefficients(d, modes(alone, d), k));
  }
  return out;
}

/// The Rayleigh policy of per-plate coefficients (`plate_rayleigh`): the first
/// plate's pair for the whole structure when every plate's agrees with it to 1e-9
/// (equal plates at other places differ by round-off), else one per material group.
[[nodiscard]] inline fem::Rayleigh rayleigh_policy(const std::vector<fem::RayleighCoefficients>& per_plate) {
  const auto near = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); };
  const bool same = std::all_of(per_plate.begin(), per_plate.end(), [&](const fem::RayleighCoefficients& c) {
    return near(c.alpha0, per_plate.front().alpha0) && near(c.alpha1, per_plate.front().alpha1);
  });
  if (per_plate.empty()) return {};
  if (same) return {.alpha0 = per_plate.front().alpha0, .alpha1 = per_plate.front().alpha1};
  return {.groups = per_plate};
}

}  // namespace sphfem::scenes
