#pragma once
/// \file
/// The description of a fluid–structure scene as plain data: a tank, water
/// blocks, elastic plates, numerics, probes and output. No file format here (the
/// JSON reader lives with the `sphfem-run` example, so the library stays C++20 +
/// Eigen only); `validate` checks a scene once, before any work starts.
///
/// Units are SI throughout (m, s, Pa, kg/m³). Coordinates: x to the right, y up,
/// the tank occupies `[0, tank.width] × [0, tank.height]`.
///
/// A 3-D scene (`dimension = 3`) is held as its vertical section, the same fields,
/// plus an extent along the depth of every box (`Rect::depth0`, `Rect::depth`,
/// `Tank::depth`; the probes' `pressure_depth`, `gravity_depth`). The library's 3-D
/// space has z up (the last axis is vertical, as in 2-D), so a section point
/// `(x, y)` at depth `d` is the 3-D point `(x, d, y)`; the JSON format of a 3-D
/// scene is written in those 3-D coordinates (docs/scenes.md, "3-D scenes"). Each field's default is
/// the default of its JSON key in docs/scenes.md; for keys the JSON format
/// requires (tank, water, dx, plate shape, material, divisions) the struct
/// carries the values of the paper's 10 mm plate scene (examples/scenes/).
///
/// Error paths in messages are JSON pointers into the scene file
/// (`/plates/0/material/E`), so a message from `validate` names the key to fix.

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <sphfem/core/error.hpp>
#include <sphfem/core/polygon.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::scenes {

/// An axis-aligned rectangle: lower-left corner `(x0, y0)` and size, m.
struct Rect {
  double x0 = 0.0;      ///< left edge, m
  double y0 = 0.0;      ///< bottom edge, m
  double width = 0.0;   ///< extent along x, m (> 0)
  double height = 0.0;  ///< extent along y, m (> 0)
  double depth0 = 0.0;  ///< 3-D: front face along the depth axis (the library's y), m; 0 in 2-D
  double depth = 0.0;   ///< 3-D: extent along the depth axis, m (> 0); 0 in 2-D
  /// Right edge, m.
  [[nodiscard]] double x1() const { return x0 + width; }
  /// Top edge, m.
  [[nodiscard]] double y1() const { return y0 + height; }
  /// 3-D: back face along the depth axis, m.
  [[nodiscard]] double depth1() const { return depth0 + depth; }
  bool operator==(const Rect&) const = default;
};

/// A point, m.
using Point = std::array<double, 2>;

/// One side of a rectangle (tank or plate); in 3-D, one face of a box (`front`
/// and `back`: the faces at the lower and upper end of the depth axis; 3-D only).
enum class Edge { bottom, right, top, left, front, back };

/// A set of sides (tank walls, clamped plate edges; in 3-D faces, each side of the
/// section standing for the face along the whole depth).
struct Edges {
  bool bottom = false;  ///< y = y0 side
  bool right = false;   ///< x = x1 side
  bool top = false;     ///< y = y1 side
  bool left = false;    ///< x = x0 side
  bool front = false;   ///< 3-D: depth = depth0 face
  bool back = false;    ///< 3-D: depth = depth1 face
  /// Whether side `e` is in the set.
  [[nodiscard]] bool has(Edge e) const {
    switch (e) {
      case Edge::bottom: return bottom;
      case Edge::right: return right;
      case Edge::top: return top;
      case Edge::left: return left;
      case Edge::front: return front;
      case Edge::back: return back;
    }
    return false;
  }
  /// Whether the set is non-empty.
  [[nodiscard]] bool any() const { return bottom || right || top || left || front || back; }
  bool operator==(const Edges&) const = default;
};

/// The tank: `[0, width] × [0, height]` with solid walls on the listed sides (an
/// open side lets particles leave the domain; a top wall is rarely needed),
/// free-slip unless listed in `no_slip`, and optionally periodic along x.
struct Tank {
  double width = 0.8;   ///< extent along x, m (> 0); JSON: required
  double height = 0.6;  ///< extent along y, m (> 0); JSON: required
  double depth = 0.0;   ///< 3-D: extent along the depth axis, m (> 0; JSON: required); 0 in 2-D
  /// Solid walls (3-D: JSON default every face but the top, front and back included).
  Edges walls{.bottom = true, .right = true, .top = false, .left = true};
  Edges no_slip{};      ///< the solid walls that are no-slip (default: none)
  /// Speed of each no-slip wall along itself (bottom, right, top, left: `Edge`
  /// order), m/s: +x for the bottom and top, +y for the sides; JSON `wall_speed`:
  /// `{"top": 0.1}` (default: every wall at rest).
  std::array<double, 4> wall_speed{};
  /// What leaves through the right end comes in at the left (left and right walls
  /// off; no plates).
  bool periodic_x = false;
  /// The solid walls hold the plates' nodes too (`fem::Structure::set_walls`, a penalty
  /// of 1000 E): a soft plate that the flow lays down stays in the tank (3-D: the
  /// tank's faces). Needs Wilson-θ or Newmark with γ > 0.5 (the others gain energy at
  /// the walls).
  bool structure_walls = false;
  /// The tank's own motion, a translation `motion_amplitude · sin(motion_omega t +
  /// motion_phase)` (m, rad/s, rad): a sloshing tank. The run is made in the tank's
  /// frame, where the fluid and the plates feel `g − a(t)` (`frame_gravity`): the
  /// outputs are positions and velocities relative to the tank. JSON `motion`:
  /// `{"amplitude": [ax, ay], "omega": w, "phase": p}`; default: at rest.
  Point motion_amplitude{0.0, 0.0};
  double motion_omega = 0.0;  ///< rad/s, >= 0
  double motion_phase = 0.0;  ///< rad
  /// True when the tank moves (a non-zero amplitude at a non-zero frequency).
  [[nodiscard]] bool moves() const { return motion_amplitude != Point{0.0, 0.0} && motion_omega > 0.0; }
  bool operator==(const Tank&) const = default;
};

/// Linear elastic (St Venant–Kirchhoff) plate material.
struct Material {
  double E = 5.0e6;     ///< Young's modulus, Pa (> 0); JSON: required
  double nu = 0.45;     ///< Poisson's ratio, (-1, 0.5); JSON: required
  double rho = 1300.0;  ///< density, kg/m³ (> 0); JSON: required
  bool operator==(const Material&) const = default;
};

/// How the plate's damping is given: none, a ratio ζ on two modes, or Rayleigh α₀, α₁.
enum class DampingType { none, zeta, rayleigh };

/// Rayleigh damping `C = α₀M + α₁K` (METHOD.md §2), given directly or from ζ on
/// modes `mode_i`, `mode_j` of the clamped plate (`α₀ = 2ζω_iω_j/(ω_i+ω_j)`,
/// `α₁ = 2ζ/(ω_i+ω_j)`). `type = none` compiles no damping code.
struct Damping {
  DampingType type = DampingType::none;  ///< which of the forms below is used
  double zeta = 0.0;    ///< damping ratio on the two modes, [0, 1] (type zeta)
  int mode_i = 1;       ///< first mode (1 = lowest), >= 1 (type zeta)
  int mode_j = 2;       ///< second mode, >= 1, != mode_i (type zeta)
  double alpha0 = 0.0;  ///< mass-proportional coefficient, 1/s, >= 0 (type rayleigh)
  double alpha1 = 0.0;  ///< stiffness-proportional coefficient, s, >= 0 (type rayleigh)
  bool operator==(const Damping&) const = default;
};

/// Finite element of the plate: full-integration bilinear quad (locks in bending),
/// the enhanced-strain quad that does not lock (St Venant–Kirchhoff), or the same
/// quad with the compressible neo-Hookean law (plane strain only; for plates too soft
/// for St Venant–Kirchhoff, which is crushed under a pressure above ≈ 0.7 E).
enum class ElementType { q4, q4_eas, q4_eas_neo_hookean };

/// 2-D reduction of the plate: plane strain (spans the tank) or plane stress.
enum class PlaneModel { strain, stress };

/// An elastic plate meshed as a structured `nx × ny` grid of quads over `shape`.
struct Plate {
  std::string name = "plate";                     ///< label in outputs
  Rect shape{.x0 = 0.395, .y0 = 0.0, .width = 0.01, .height = 0.1};  ///< m; JSON: required
  Edges clamped{.bottom = true};                  ///< clamped (fixed) sides, at least one
  Material material{};                            ///< elastic constants
  Damping damping{};                              ///< structural damping
  ElementType element = ElementType::q4_eas;      ///< element formulation
  Index nx = 4;                                   ///< elements along x, >= 1; JSON: required
  Index ny = 30;                                  ///< elements along y, >= 1; JSON: required
  PlaneModel plane = PlaneModel::strain;          ///< 2-D reduction
  Index nd = 1;                                   ///< 3-D: elements along the depth, >= 1
  /// 3-D: every node held along the depth axis (u = 0 there): the plane-strain plate
  /// of a 2-D scene extruded in depth, between free-slip front and back walls.
  bool hold_depth = false;
  bool operator==(const Plate&) const = default;
};

/// SPH smoothing kernel.
enum class KernelType { cubic_spline, wendland_c2, quintic, cubic_spline_tc };
/// Equation of state: Tait (paper eq. 3) or linear `P = c₀²(ρ - ρ₀)`.
enum class EosType { tait, linear };
/// Fluid time integrator: leap-frog kick-drift-kick (paper) or velocity Verlet.
enum class FluidIntegrator { leapfrog, verlet };
/// The tank's solid walls: mirror ghosts (paper) or fixed wall particles with the
/// pressure extrapolated from the fluid (Adami et al. 2012; sph/wall_particles.hpp).
enum class WallModelType { mirror, fixed_particles };
/// Structure time integrator: Wilson-θ (paper), Newmark, explicit central difference.
enum class StructureIntegrator { wilson, newmark, central_difference };
/// Fluid–structure coupling: the paper's contact mechanics (the seam for others).
enum class CouplingType { contact };
/// Viscosity: Monaghan's artificial viscosity (paper) or the laminar viscosity of
/// Morris et al. 1997 (a physical ν; `sph::Morris`).
enum class ViscosityModel { monaghan, laminar };
/// How the contact force reaches the particles (`contact::ContactKick`): an impulse
/// before the drift (default, inelastic) or the paper's acceleration held over the step.
enum class ContactKickType { before_drift, held_over_step };

/// Equation of state and the fluid's reference density.
struct Eos {
  EosType type = EosType::tait;  ///< Tait or linear
  double rho0 = 1000.0;          ///< reference density, kg/m³ (> 0)
  double gamma = 7.0;            ///< Tait exponent, [1, 10] (Tait only)
  std::optional<double> c0{};    ///< sound speed, m/s (> 0); empty = auto: 10·√(2 g H_max)
  bool operator==(const Eos&) const = default;
};

/// Structure time integration.
struct StructureScheme {
  StructureIntegrator type = StructureIntegrator::wilson;  ///< integrator
  double theta = 1.42;  ///< Wilson θ, [1, 2] (unconditionally stable for θ >= 1.37)
  double gamma = 0.5;   ///< Newmark γ, [0.5, 1]
  double beta = 0.25;   ///< Newmark β, (0, 0.5]
  int substeps = 1;     ///< structure steps per fluid step, [1, 1000]
  bool operator==(const StructureScheme&) const = default;
};

/// Numerical parameters of the fluid and of the time marching.
struct Numerics {
  KernelType kernel = KernelType::cubic_spline;  ///< SPH kernel
  double h_over_dx = 1.33;   ///< smoothing length / particle spacing, [1, 3]
  Eos eos{};                 ///< equation of state
  ViscosityModel viscosity = ViscosityModel::monaghan;  ///< viscosity model
  double alpha = 1.0;        ///< artificial viscosity α, >= 0 (α = β = 0: no viscosity; Monaghan)
  double beta = 0.2;         ///< artificial viscosity β, >= 0 (Monaghan)
  double nu = 1.0e-6;        ///< kinematic viscosity ν, m²/s, > 0 (laminar; water at 20 °C)
  double xsph_eps = 0.05;    ///< XSPH ε, [0, 1] (0: no XSPH)
  double delta = 0.0;        ///< δ-SPH density diffusion δ, [0, 1] (0: off)
  FluidIntegrator fluid_integrator = FluidIntegrator::leapfrog;  ///< fluid integrator
  WallModelType wall_model = WallModelType::mirror;  ///< how the tank's solid walls act on the fluid
  StructureScheme structure{};  ///< structure integrator
  std::optional<double> dt = 2.0e-5;  ///< fixed time step, s (> 0); empty = adaptive (CFL)
  double cfl = 0.25;         ///< Courant number of the adaptive step, (0, 1]
  double end_time = 1.0;     ///< simulated time, s (> 0)
  bool operator==(const Numerics&) const = default;
};

/// Fluid–structure coupling parameters.
struct Coupling {
  CouplingType type = CouplingType::contact;  ///< coupling method
  double radius_over_dx = 0.5;  ///< contact radius r_c / dx, (0, 2]
  int max_iterations = 20;      ///< active-set / geometry iterations per step, [1, 1000]
  ContactKickType kick = ContactKickType::before_drift;  ///< how λ acts on the particles
  bool operator==(const Coupling&) const = default;
};


/// How a pressure probe treats negative (tensile) pressure.
enum class Tension { report, clip };

/// How the pressure probes read (sph::PressureSensor; docs/validation.md, "Wall
/// pressure"). The defaults are a point sampled at the probe instants, as a bare
/// SPH interpolation reads.
struct PressureSensor {
  double diameter = 0.0;     ///< sensing face diameter, m, >= 0 (0: a point; > 0: the probe must lie on a solid wall)
  int face_points = 5;       ///< face sample points, [1, 64]
  double min_support = 0.0;  ///< kernel support below which a face point reads dry (0), [0, 1)
  bool time_average = false; ///< average over each sample interval (every fluid step), not one instantaneous sample
  Tension tension = Tension::report;  ///< negative pressure: reported or clipped to 0
  bool operator==(const PressureSensor&) const = default;
};

/// What is sampled into the CSV time series.
struct Probes {
  std::vector<Point> pressure{};      ///< pressure probe positions, m (inside the tank, walls included)
  std::vector<double> pressure_depth{};  ///< 3-D: each probe's position along the depth axis, m; empty in 2-D
  PressureSensor sensor{};            ///< how each pressure probe reads
  bool plate_tip = false;             ///< record tip.csv (first plate: mid-point of the side opposite its first clamped side)
  bool surge_front = false;           ///< record the surge front (largest x of the water)
  std::vector<double> water_gauges{}; ///< x positions of water-height gauges, m (in [0, tank.width])
  double rate_hz = 1000.0;            ///< sampling rate, Hz (> 0; paper: 1000)
  bool operator==(const Probes&) const = default;
};

/// ParaView frames.
struct Output {
  double frames_per_second = 50.0;            ///< VTU frames per simulated second, >= 0 (0: none)
  std::string fluid_folder = "fluid";         ///< subfolder of --out for fluid frames (+ fluid.pvd)
  std::string structure_folder = "structure"; ///< subfolder for structure frames (+ structure.pvd)
  bool operator==(const Output&) const = default;
};

/// What `--quick` changes: a coarser spacing, a shorter run and, if given, the step.
struct Quick {
  std::optional<double> dx{};  ///< spacing, m (> 0); empty = 2.5 × dx
  double end_time = 0.2;       ///< simulated time, s (> 0)
  /// Fixed time step, s (> 0; only where numerics.dt is fixed); empty = numerics.dt
  /// (a coarser spacing allows a longer step: the CFL and force limits scale with dx).
  std::optional<double> dt{};
  bool operator==(const Quick&) const = default;
};

/// A rigid solid: a simple polygon inside the tank (an obstacle, a step, a slope),
/// vertices in either orientation, m. JSON: `{"vertices": [[x, y], ...]}` or a
/// rectangle `{"x0", "y0", "width", "height"}`.
struct Solid {
  std::vector<Point> vertices{};  ///< >= 3, inside the tank, a simple polygon
  /// Prescribed translation (`sph::SolidMotion`): offsets (m) at times (s),
  /// interpolated linearly and held outside, plus `amplitude · sin(omega t + phase)`.
  /// JSON: `"motion": {"times", "offsets", "amplitude", "omega", "phase"}`; none: at rest.
  std::vector<double> times{};
  std::vector<Point> offsets{};   ///< m, one per time
  Point amplitude{0.0, 0.0};      ///< m
  double omega = 0.0;             ///< rad/s (>= 0)
  double phase = 0.0;             ///< rad
  bool no_slip = false;           ///< a no-slip wall (default: free-slip)
  /// True when a motion is given.
  [[nodiscard]] bool moves() const { return !times.empty() || amplitude != Point{0.0, 0.0}; }
  bool operator==(const Solid&) const = default;
};

/// A whole scene.
struct Scene {
  int dimension = 2;                        ///< 2 or 3 (JSON "dimension", default 2)
  std::string name = "scene";               ///< label (file stem by convention)
  std::string description{};                ///< free text
  Tank tank{};                              ///< the tank; JSON: required
  std::vector<Rect> water{{.x0 = 0.0, .y0 = 0.0, .width = 0.2, .height = 0.4}};  ///< water blocks; JSON: required, >= 1
  std::vector<Plate> plates{};              ///< elastic plates (may be empty: fluid only)
  /// Rigid solids (fixed wall particles on the fluid's lattice; docs/physics.md);
  /// the water blocks fill their rectangles around them.
  std::vector<Solid> solids{};
  Point gravity{0.0, -9.81};                ///< gravitational acceleration, m/s²
  double gravity_depth = 0.0;               ///< 3-D: its component along the depth axis, m/s²
  double dx = 0.002;                        ///< initial particle spacing, m (> 0); JSON: required
  Numerics numerics{};                      ///< numerics
  Coupling coupling{};                      ///< coupling
  Probes probes{};                          ///< probes
  Output output{};                          ///< ParaView output
  Quick quick{};                            ///< --quick overrides
  bool operator==(const Scene&) const = default;
};

/// Names of the enumerators, as spelled in the JSON format (lower case).
[[nodiscard]] constexpr const char* to_string(Edge e) {
  switch (e) {
    case Edge::bottom: return "bottom";
    case Edge::right: return "right";
    case Edge::top: return "top";
    case Edge::left: return "left";
    case Edge::front: return "front";
    case Edge::back: return "back";
  }
  return "?";
}
/// See `to_string(Edge)`.
[[nodiscard]] constexpr const char* to_string(DampingType t) {
  switch (t) {
    case DampingType::none: return "none";
    case DampingType::zeta: return "zeta";
    case DampingType::rayleigh: return "rayleigh";
  }
  return "?";
}
/// See `to_string(Edge)`.
[[nodiscard]] constexpr const char* to_string(ElementType t) {
  switch (t) {
    case ElementType::q4: return "q4";
    case ElementType::q4_eas: return "q4_eas";
    case ElementType::q4_eas_neo_hookean: return "q4_eas_neo_hookean";
  }
  return "?";
}
/// The name of element `t` in a 3-D scene: the hexahedron of the same formulation
/// (`hex8`, `hex8_eas`, `hex8_eas_neo_hookean`).
[[nodiscard]] constexpr const char* to_string_3d(ElementType t) {
  switch (t) {
    case ElementType::q4: return "hex8";
    case ElementType::q4_eas: return "hex8_eas";
    case ElementType::q4_eas_neo_hookean: return "hex8_eas_neo_hookean";
  }
  return "?";
}
/// See `to_string(Edge)`.
[[nodiscard]] constexpr const char* to_string(PlaneModel t) {
  switch (t) {
    case PlaneModel::strain: return "strain";
    case PlaneModel::stress: return "stress";
  }
  return "?";
}
/// See `to_string(Edge)`.
[[nodiscard]] constexpr const char* to_string(KernelType t) {
  switch (t) {
    case KernelType::cubic_spline: return "cubic_spline";
    case KernelType::wendland_c2: return "wendland_c2";
    case KernelType::quintic: return "quintic";
    case KernelType::cubic_spline_tc: return "cubic_spline_tc";
  }
  return "?";
}
/// See `to_string(Edge)`.
[[nodiscard]] constexpr const char* to_string(EosType t) {
  switch (t) {
    case EosType::tait: return "tait";
    case EosType::linear: return "linear";
  }
  return "?";
}
/// See `to_string(Edge)`.
[[nodiscard]] constexpr const char* to_string(FluidIntegrator t) {
  switch (t) {
    case FluidIntegrator::leapfrog: return "leapfrog";
    case FluidIntegrator::verlet: return "verlet";
  }
  return "?";
}
/// See `to_string(Edge)`.
[[nodiscard]] constexpr const char* to_string(WallModelType t) {
  switch (t) {
    case WallModelType::mirror: return "mirror";
    case WallModelType::fixed_particles: return "fixed_particles";
  }
  return "?";
}
/// See `to_string(Edge)`.
[[nodiscard]] constexpr const char* to_string(StructureIntegrator t) {
  switch (t) {
    case StructureIntegrator::wilson: return "wilson";
    case StructureIntegrator::newmark: return "newmark";
    case StructureIntegrator::central_difference: return "central_difference";
  }
  return "?";
}
/// See `to_string(Edge)`.
[[nodiscard]] constexpr const char* to_string(Tension t) {
  switch (t) {
    case Tension::report: return "report";
    case Tension::clip: return "clip";
  }
  return "?";
}
/// See `to_string(Edge)`.
[[nodiscard]] constexpr const char* to_string(CouplingType t) {
  switch (t) {
    case CouplingType::contact: return "contact";
  }
  return "?";
}
/// See `to_string(Edge)`.
[[nodiscard]] constexpr const char* to_string(ViscosityModel t) {
  switch (t) {
    case ViscosityModel::monaghan: return "monaghan";
    case ViscosityModel::laminar: return "laminar";
  }
  return "?";
}
/// See `to_string(Edge)`.
[[nodiscard]] constexpr const char* to_string(ContactKickType t) {
  switch (t) {
    case ContactKickType::before_drift: return "before_drift";
    case ContactKickType::held_over_step: return "held_over_step";
  }
  return "?";
}

/// Number of enumerators of a scene enum `E` (0, 1, … up to the first value
/// `to_string` does not name), so readers list the values without a literal count.
template <class E>
[[nodiscard]] constexpr int enumerator_count() {
  int k = 0;
  while (std::string_view(to_string(static_cast<E>(k))) != "?") ++k;
  return k;
}

namespace detail {

inline constexpr const char* where = "scene";

/// Tolerance for "inside" and "overlap" tests: round-off of decimal inputs.
[[nodiscard]] inline double geometry_tol(const Scene& s) {
  return 1e-9 * std::max({1.0, std::abs(s.tank.width), std::abs(s.tank.height)});
}

template <class E>
void check_enum(E e, const std::string& path) {
  require(std::string_view(to_string(e)) != "?", where, path, "be a known value", static_cast<int>(e));
}

inline void check_finite(double v, const std::string& path) {
  require(std::isfinite(v), where, path, "be finite", v);
}

inline void check_in(double v, double lo, double hi, const std::string& path) {
  require(std::isfinite(v) && v >= lo && v <= hi, where, path, sphfem::detail::cat("be in [", lo, ", ", hi, "]"),
          v);
}

/// The JSON key of a box's bottom (the section's y0): "y0" in 2-D, "z0" in 3-D
/// (where "y0" is its front face, `Rect::depth0`).
[[nodiscard]] inline const char* bottom_key(int dim) { return dim == 3 ? "/z0" : "/y0"; }

inline void check_rect(const Rect& r, const std::string& path, int dim = 2) {
  check_finite(r.x0, path + "/x0");
  check_finite(r.y0, path + bottom_key(dim));
  require_positive(r.width, where, path + "/width");
  require_positive(r.height, where, path + "/height");
  if (dim == 3) {
    check_finite(r.depth0, path + "/y0");
    require_positive(r.depth, where, path + "/depth");
  }
}

/// A box as its ranges in the scene file's coordinates (3-D: z up, y the depth).
[[nodiscard]] inline std::string rect_text(const Rect& r, int dim = 2) {
  using sphfem::detail::cat;
  if (dim == 3)
    return cat("x [", r.x0, ", ", r.x1(), "], y [", r.depth0, ", ", r.depth1(), "], z [", r.y0, ", ", r.y1(), "]");
  return cat("x [", r.x0, ", ", r.x1(), "], y [", r.y0, ", ", r.y1(), "]");
}

/// The tank's ranges, as `rect_text` writes a box's.
[[nodiscard]] inline std::string tank_text(const Tank& t, int dim = 2) {
  using sphfem::detail::cat;
  if (dim == 3) return cat("x [0, ", t.width, "], y [0, ", t.depth, "], z [0, ", t.height, "]");
  return cat("x [0, ", t.width, "], y [0, ", t.height, "]");
}

inline void check_inside_tank(const Rect& r, const Tank& t, double tol, const std::string& path, int dim = 2) {
  bool ok = r.x0 >= -tol && r.y0 >= -tol && r.x1() <= t.width + tol && r.y1() <= t.height + tol;
  if (dim == 3) ok = ok && r.depth0 >= -tol && r.depth1() <= t.depth + tol;
  require(ok, where, path, sphfem::detail::cat("lie inside the tank ", tank_text(t, dim)), rect_text(r, dim));
}

/// Whether two rectangles share an area larger than round-off (touching is fine);
/// in 3-D, whether the two boxes share a volume.
[[nodiscard]] inline bool overlap(const Rect& a, const Rect& b, double tol, int dim = 2) {
  const double ox = std::min(a.x1(), b.x1()) - std::max(a.x0, b.x0);
  const double oy = std::min(a.y1(), b.y1()) - std::max(a.y0, b.y0);
  const double od = dim == 3 ? std::min(a.depth1(), b.depth1()) - std::max(a.depth0, b.depth0) : 1.0;
  return ox > tol && oy > tol && od > tol;
}

/// The solid as a polygon of the 2-D space `S` (default: the library's double one).
template <SpaceLike S = Space2d>
[[nodiscard]] Polygon<S> polygon(const Solid& solid) {
  using Scalar = typename S::Scalar;
  Polygon<S> p;
  for (const Point& v : solid.vertices) p.vertices.emplace_back(static_cast<Scalar>(v[0]), static_cast<Scalar>(v[1]));
  return p;
}

/// The rectangle as a polygon, shrunk by `inset` on every side.
[[nodiscard]] inline Polygon<Space2d> polygon(const Rect& r, double inset = 0) {
  using V = Space2d::Vector;
  return rectangle(Box<Space2d>{V(r.x0 + inset, r.y0 + inset), V(r.x1() - inset, r.y1() - inset)});
}

/// The solids: each simple and inside the tank, none overlapping or touching
/// another; plates not overlapping a solid (touching is fine); no water block wholly
/// inside one; with any solid, the water blocks' corners on the tank's lattice (so
/// that water and solid particles share one lattice).
inline void check_solids(const Scene& s, double tol) {
  using sphfem::detail::cat;
  std::vector<Polygon<Space2d>> polys;
  for (std::size_t k = 0; k < s.solids.size(); ++k) {
    const std::string p = cat("/solids/", k);
    const Solid& solid = s.solids[k];
    for (std::size_t i = 0; i < solid.vertices.size(); ++i) {
      const Point& v = solid.vertices[i];
      check_finite(v[0], cat(p, "/vertices/", i, "/0"));
      check_finite(v[1], cat(p, "/vertices/", i, "/1"));
      // Along a periodic x a solid may run on past the ends (a channel wall must
      // extend a support radius beyond both: solids are not copied across them).
      const bool x_in = s.tank.periodic_x || (v[0] >= -tol && v[0] <= s.tank.width + tol);
      require(x_in && v[1] >= -tol && v[1] <= s.tank.height + tol, where, cat(p, "/vertices/", i),
              cat("lie inside the tank x [0, ", s.tank.width, "], y [0, ", s.tank.height, "]",
                  s.tank.periodic_x ? " (any x: periodic)" : ""),
              cat("(", v[0], ", ", v[1], ")"));
    }
    polys.push_back(polygon(solid));
    polys.back().validate(where, p + "/vertices");
    if (solid.moves()) {
      const std::string m = p + "/motion";
      require(solid.times.size() == solid.offsets.size(), where, m + "/offsets", "hold one offset per time",
              cat(solid.offsets.size(), " offsets, ", solid.times.size(), " times"));
      for (std::size_t i = 0; i < solid.times.size(); ++i) {
        check_finite(solid.times[i], cat(m, "/times/", i));
        require(i == 0 || solid.times[i] > solid.times[i - 1], where, cat(m, "/times/", i), "be greater than the time before",
                solid.times[i]);
        check_finite(solid.offsets[i][0], cat(m, "/offsets/", i, "/0"));
        check_finite(solid.offsets[i][1], cat(m, "/offsets/", i, "/1"));
      }
      check_finite(solid.amplitude[0], m + "/amplitude/0");
      check_finite(solid.amplitude[1], m + "/amplitude/1");
      require(std::isfinite(solid.omega) && solid.omega >= 0, where, m + "/omega", "be finite and >= 0", solid.omega);
      check_finite(solid.phase, m + "/phase");
      // Every vertex at every point of the table, the amplitude either way, stays
      // within the tank's solid walls (an open top may be left: a gate lifted out).
      std::vector<Point> at = solid.offsets;
      if (at.empty()) at.push_back({0.0, 0.0});
      for (std::size_t i = 0; i < at.size(); ++i)
        for (const double sign : {-1.0, 1.0})
          for (const Point& v : solid.vertices) {
            const double x = v[0] + at[i][0] + sign * solid.amplitude[0], y = v[1] + at[i][1] + sign * solid.amplitude[1];
            const bool out = (s.tank.walls.left && x < -tol) || (s.tank.walls.right && x > s.tank.width + tol) ||
                             (s.tank.walls.bottom && y < -tol) || (s.tank.walls.top && y > s.tank.height + tol);
            require(!out, where, solid.offsets.empty() ? m + "/amplitude" : cat(m, "/offsets/", i),
                    "keep the solid inside the tank's walls", cat("a vertex reaches (", x, ", ", y, ")"));
          }
    }
    for (std::size_t j = 0; j < k; ++j)
      require(!overlap(polys.back(), polys[j]), where, p, cat("not overlap or touch /solids/", j), "an overlap");
    for (std::size_t j = 0; j < s.plates.size(); ++j)
      require(!overlap(polys.back(), polygon(s.plates[j].shape, tol)), where, cat("/plates/", j),
              cat("not overlap the solid ", p), rect_text(s.plates[j].shape));
    for (std::size_t j = 0; j < s.water.size(); ++j) {
      const Rect& w = s.water[j];
      const Polygon<Space2d> r = polygon(w, tol);
      bool inside = true;
      for (const auto& v : r.vertices) inside = inside && polys.back().contains(v);
      bool crossed = false;
      for (std::size_t a = 0; a < r.size() && !crossed; ++a)
        for (std::size_t b = 0; b < polys.back().size() && !crossed; ++b)
          crossed = Polygon<Space2d>::segments_meet(r.vertex(a), r.vertex(a + 1), polys.back().vertex(b),
                                                    polys.back().vertex(b + 1));
      require(!(inside && !crossed), where, cat("/water/", j), cat("not lie wholly inside the solid ", p),
              rect_text(w));
    }
  }
  if (s.solids.empty()) return;
  const auto on_lattice = [&](double x) { return std::abs(x / s.dx - std::round(x / s.dx)) <= 1e-6; };
  for (std::size_t j = 0; j < s.water.size(); ++j) {
    const Rect& w = s.water[j];
    const std::string rule = cat("be a whole number of dx = ", s.dx, " m when the scene has solids (water and solids share the tank's lattice)");
    require(on_lattice(w.x0), where, cat("/water/", j, "/x0"), rule, w.x0);
    require(on_lattice(w.y0), where, cat("/water/", j, "/y0"), rule, w.y0);
  }
}

/// Each clamped side of each plate held by something: every node of the side on a
/// solid wall of the tank or on (or in) a rigid solid at rest, within `tol`.
inline void check_clamps(const Scene& s, double tol) {
  using sphfem::detail::cat;
  std::vector<Polygon<Space2d>> resting;
  for (const Solid& solid : s.solids)
    if (!solid.moves()) resting.push_back(polygon(solid));
  const Edges& w = s.tank.walls;
  const bool three = s.dimension == 3;
  for (std::size_t k = 0; k < s.plates.size(); ++k) {
    const Plate& pl = s.plates[k];
    const Rect& r = pl.shape;
    if (three) {
      // The front and back faces: on the tank's front or back wall (3-D has no rigid solids).
      const bool front_on = (w.front && std::abs(r.depth0) <= tol) || (w.back && std::abs(r.depth0 - s.tank.depth) <= tol);
      const bool back_on = (w.back && std::abs(r.depth1() - s.tank.depth) <= tol) || (w.front && std::abs(r.depth1()) <= tol);
      require(!pl.clamped.front || front_on, where, cat("/plates/", k, "/clamped"),
              "name faces that lie on a solid wall of the tank (a clamp needs something to hold it)",
              cat("\"front\" at y = ", r.depth0));
      require(!pl.clamped.back || back_on, where, cat("/plates/", k, "/clamped"),
              "name faces that lie on a solid wall of the tank (a clamp needs something to hold it)",
              cat("\"back\" at y = ", r.depth1()));
    }
    // Side, its end points, and the tank wall whose line it may lie on.
    struct Side {
      Edge edge;
      Point a, b;
      Index n;
      bool on_wall;
    };
    const Side sides[] = {
        {Edge::bottom, {r.x0, r.y0}, {r.x1(), r.y0}, pl.nx,
         (w.bottom && std::abs(r.y0) <= tol) || (w.top && std::abs(r.y0 - s.tank.height) <= tol)},
        {Edge::right, {r.x1(), r.y0}, {r.x1(), r.y1()}, pl.ny,
         (w.right && std::abs(r.x1() - s.tank.width) <= tol) || (w.left && std::abs(r.x1()) <= tol)},
        {Edge::top, {r.x0, r.y1()}, {r.x1(), r.y1()}, pl.nx,
         (w.top && std::abs(r.y1() - s.tank.height) <= tol) || (w.bottom && std::abs(r.y1()) <= tol)},
        {Edge::left, {r.x0, r.y0}, {r.x0, r.y1()}, pl.ny,
         (w.left && std::abs(r.x0) <= tol) || (w.right && std::abs(r.x0 - s.tank.width) <= tol)}};
    for (const Side& side : sides) {
      if (!pl.clamped.has(side.edge) || side.on_wall) continue;
      bool held = true;
      for (Index i = 0; i <= side.n && held; ++i) {
        const double t = static_cast<double>(i) / static_cast<double>(side.n);
        const Space2d::Vector x(side.a[0] + t * (side.b[0] - side.a[0]), side.a[1] + t * (side.b[1] - side.a[1]));
        held = std::any_of(resting.begin(), resting.end(), [&](const Polygon<Space2d>& p) {
          return p.contains(x) || p.boundary_distance(x) <= tol;
        });
      }
      require(held, where, cat("/plates/", k, "/clamped"),
              cat("name sides that lie on a solid wall of the tank or on a rigid solid at rest (a clamp needs "
                  "something to hold it)"),
              cat("\"", to_string(side.edge), three ? "\" face from (x, z) = (" : "\" from (", side.a[0], ", ",
                  side.a[1], ") to (", side.b[0], ", ", side.b[1], ")"));
    }
  }
}

inline void check_relative_folder(const std::string& f, const std::string& path) {
  bool ok = !f.empty() && f.front() != '/';
  std::size_t start = 0;
  while (ok) {
    const std::size_t slash = f.find('/', start);
    const std::string part = f.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (part == "..") ok = false;
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  require(ok, where, path, "be a non-empty relative folder name without '..'", f);
}

/// What a 3-D scene cannot hold yet: rigid solids, no-slip or moving walls, a
/// periodic axis, a moving tank, fixed wall particles, sensing faces and water
/// gauges (each refused with its key).
inline void check_3d_only(const Scene& s) {
  const char* why = " in a 3-D scene (docs/scenes.md, \"3-D scenes\")";
  require(s.solids.empty(), where, "/solids", sphfem::detail::cat("be empty", why), sphfem::detail::cat(s.solids.size(), " solids"));
  require(!s.tank.no_slip.any(), where, "/tank/no_slip", sphfem::detail::cat("be empty", why), "a no-slip wall");
  require(!s.tank.periodic_x, where, "/tank/periodic_x", sphfem::detail::cat("be false", why), "true");
  require(s.tank.motion_amplitude == Point{0.0, 0.0} && s.tank.motion_omega == 0.0, where, "/tank/motion",
          sphfem::detail::cat("not be given", why), "a motion");
  require(s.numerics.wall_model == WallModelType::mirror, where, "/numerics/wall_model",
          sphfem::detail::cat("be \"mirror\"", why), to_string(s.numerics.wall_model));
  require(s.probes.sensor.diameter == 0.0, where, "/probes/sensor/diameter",
          sphfem::detail::cat("be 0 (point probes)", why), s.probes.sensor.diameter);
  require(s.probes.water_gauges.empty(), where, "/probes/water_gauges", sphfem::detail::cat("be empty", why),
          sphfem::detail::cat(s.probes.water_gauges.size(), " gauges"));
}

/// The 3-D parts a 2-D scene must leave out: front and back faces, extents in depth.
inline void check_2d_only(const Scene& s) {
  using sphfem::detail::cat;
  const char* rule = "list no \"front\" or \"back\" in a 2-D scene (faces of a 3-D box)";
  require(!s.tank.walls.front && !s.tank.walls.back, where, "/tank/walls", rule, "\"front\" or \"back\"");
  require(!s.tank.no_slip.front && !s.tank.no_slip.back, where, "/tank/no_slip", rule, "\"front\" or \"back\"");
  for (std::size_t k = 0; k < s.plates.size(); ++k) {
    const Plate& p = s.plates[k];
    require(!p.clamped.front && !p.clamped.back, where, cat("/plates/", k, "/clamped"), rule, "\"front\" or \"back\"");
    require(p.shape.depth0 == 0.0 && p.shape.depth == 0.0, where, cat("/plates/", k, "/depth"), "be 0 in a 2-D scene",
            p.shape.depth);
  }
  for (std::size_t k = 0; k < s.water.size(); ++k)
    require(s.water[k].depth0 == 0.0 && s.water[k].depth == 0.0, where, cat("/water/", k, "/depth"),
            "be 0 in a 2-D scene", s.water[k].depth);
}

}  // namespace detail

/// Checks every rule of the scene format (docs/scenes.md) and throws
/// `std::invalid_argument("sphfem::scene: <JSON pointer> must <rule> (got <value>)")`
/// on the first violation: sizes and spacing > 0; water blocks and plates inside
/// the tank, not overlapping each other nor a plate (touching is allowed); solids
/// simple, inside the tank, apart, not overlapping a plate, no water block wholly
/// inside one, motions finite with ascending times that keep them within the tank's
/// walls, and with solids the water blocks' corners on the tank's lattice; no-slip
/// only on solid walls, only no-slip walls sliding, a periodic x without side walls
/// or plates; water
/// blocks at least dx in size; material E > 0, -1 < ν < 0.5, ρ > 0; damping ratios and
/// modes in range; numerics in their ranges; probes inside the tank; known enum values.
/// A 3-D scene (`dimension` 3) is checked the same way on its boxes (a depth > 0 and
/// inside the tank's; overlaps in volume), with no front or back face in a 2-D scene
/// and none of the 2-D-only features in a 3-D one (`detail::check_3d_only`).
inline void validate(const Scene& s) {
  using detail::check_enum;
  using detail::check_in;
  using detail::where;
  using sphfem::detail::cat;
  const double tol = detail::geometry_tol(s);

  require(s.dimension == 2 || s.dimension == 3, where, "/dimension", "be 2 or 3", s.dimension);
  const int dim = s.dimension;
  const bool three = dim == 3;
  require_positive(s.tank.width, where, "/tank/width");
  require_positive(s.tank.height, where, "/tank/height");
  if (three)
    require_positive(s.tank.depth, where, "/tank/depth");
  else
    require(s.tank.depth == 0.0, where, "/tank/depth", "be 0 in a 2-D scene (a 3-D scene has \"dimension\": 3)",
            s.tank.depth);
  require_positive(s.dx, where, "/dx");
  const double smallest = three ? std::min({s.tank.width, s.tank.height, s.tank.depth}) : std::min(s.tank.width, s.tank.height);
  require(s.dx < smallest, where, "/dx", cat("be smaller than the tank (", smallest, " m)"), s.dx);
  detail::check_finite(s.gravity[0], "/gravity/0");
  detail::check_finite(s.gravity[1], three ? "/gravity/2" : "/gravity/1");
  detail::check_finite(s.gravity_depth, "/gravity/1");
  require(three || s.gravity_depth == 0.0, where, "/gravity", "have two components in a 2-D scene", s.gravity_depth);
  if (three) detail::check_3d_only(s);
  else detail::check_2d_only(s);
  for (const Edge e : {Edge::bottom, Edge::right, Edge::top, Edge::left}) {
    const std::string side = to_string(e);
    require(!s.tank.no_slip.has(e) || s.tank.walls.has(e), where, "/tank/no_slip",
            cat("list solid walls only (\"", side, "\" is not in /tank/walls)"), side);
    const double speed = s.tank.wall_speed[static_cast<std::size_t>(e)];
    detail::check_finite(speed, "/tank/wall_speed/" + side);
    require(speed == 0.0 || s.tank.no_slip.has(e), where, "/tank/wall_speed/" + side,
            "be 0 unless the wall is in /tank/no_slip (only a no-slip wall drags the fluid)", speed);
  }
  detail::check_finite(s.tank.motion_amplitude[0], "/tank/motion/amplitude/0");
  detail::check_finite(s.tank.motion_amplitude[1], "/tank/motion/amplitude/1");
  require(std::isfinite(s.tank.motion_omega) && s.tank.motion_omega >= 0.0, where, "/tank/motion/omega",
          "be finite and >= 0", s.tank.motion_omega);
  detail::check_finite(s.tank.motion_phase, "/tank/motion/phase");
  if (s.tank.periodic_x) {
    require(!s.tank.walls.left && !s.tank.walls.right, where, "/tank/periodic_x",
            "be false while /tank/walls lists \"left\" or \"right\"", "true");
    require(s.plates.empty(), where, "/plates", "be empty with /tank/periodic_x (the contact does not see across the ends)",
            cat(s.plates.size(), " plates"));
  }

  require(!s.water.empty(), where, "/water", "hold at least one block", "[]");
  for (std::size_t k = 0; k < s.water.size(); ++k) {
    const std::string p = cat("/water/", k);
    const Rect& w = s.water[k];
    detail::check_rect(w, p, dim);
    require(w.width >= s.dx * (1 - 1e-9), where, p + "/width", cat("be >= dx = ", s.dx, " m"), w.width);
    require(w.height >= s.dx * (1 - 1e-9), where, p + "/height", cat("be >= dx = ", s.dx, " m"), w.height);
    if (three) require(w.depth >= s.dx * (1 - 1e-9), where, p + "/depth", cat("be >= dx = ", s.dx, " m"), w.depth);
    detail::check_inside_tank(w, s.tank, tol, p, dim);
    for (std::size_t j = 0; j < k; ++j)
      require(!detail::overlap(w, s.water[j], tol, dim), where, p,
              cat("not overlap /water/", j, " (", detail::rect_text(s.water[j], dim), ")"), detail::rect_text(w, dim));
  }

  for (std::size_t k = 0; k < s.plates.size(); ++k) {
    const std::string p = cat("/plates/", k);
    const Plate& pl = s.plates[k];
    detail::check_rect(pl.shape, p, dim);
    detail::check_inside_tank(pl.shape, s.tank, tol, p, dim);
    for (std::size_t j = 0; j < k; ++j)
      require(!detail::overlap(pl.shape, s.plates[j].shape, tol, dim), where, p,
              cat("not overlap /plates/", j, " (", detail::rect_text(s.plates[j].shape, dim), ")"),
              detail::rect_text(pl.shape, dim));
    for (std::size_t w = 0; w < s.water.size(); ++w)
      require(!detail::overlap(s.water[w], pl.shape, tol, dim), where, cat("/water/", w),
              cat("not overlap the plate ", p, " (", detail::rect_text(pl.shape, dim), ")"),
              detail::rect_text(s.water[w], dim));
    require(pl.clamped.any(), where, p + "/clamped",
            three ? "name at least one face (bottom, right, top, left, front, back)"
                  : "name at least one side (bottom, right, top, left)",
            "[]");
    require_positive(pl.material.E, where, p + "/material/E");
    require(std::isfinite(pl.material.nu) && pl.material.nu > -1.0 && pl.material.nu < 0.5, where,
            p + "/material/nu", "be in (-1, 0.5)", pl.material.nu);
    require_positive(pl.material.rho, where, p + "/material/rho");
    check_enum(pl.damping.type, p + "/damping/type");
    if (pl.damping.type == DampingType::zeta) {
      check_in(pl.damping.zeta, 0.0, 1.0, p + "/damping/zeta");
      require(pl.damping.mode_i >= 1, where, p + "/damping/modes/0", "be >= 1", pl.damping.mode_i);
      require(pl.damping.mode_j >= 1 && pl.damping.mode_j != pl.damping.mode_i, where, p + "/damping/modes/1",
              cat("be >= 1 and differ from the first mode ", pl.damping.mode_i), pl.damping.mode_j);
    } else if (pl.damping.type == DampingType::rayleigh) {
      require_non_negative(pl.damping.alpha0, where, p + "/damping/alpha0");
      require_non_negative(pl.damping.alpha1, where, p + "/damping/alpha1");
    }
    check_enum(pl.element, p + "/element");
    check_enum(pl.plane, p + "/plane");
    require(pl.element != ElementType::q4_eas_neo_hookean || pl.plane == PlaneModel::strain, where, p + "/plane",
            "be \"strain\" for the element \"q4_eas_neo_hookean\" (its law is plane strain)", to_string(pl.plane));
    require(pl.nx >= 1 && pl.nx <= 100000, where, p + "/divisions/0", "be in [1, 100000]", pl.nx);
    require(pl.ny >= 1 && pl.ny <= 100000, where, p + (three ? "/divisions/2" : "/divisions/1"), "be in [1, 100000]", pl.ny);
    if (three) {
      require(pl.nd >= 1 && pl.nd <= 100000, where, p + "/divisions/1", "be in [1, 100000]", pl.nd);
      // Hexahedra: the 2-D plane model does not apply.
      require(pl.plane == PlaneModel::strain, where, p + "/plane", "not be given in a 3-D scene", to_string(pl.plane));
    } else {
      require(pl.nd == 1, where, p + "/divisions", "have two entries in a 2-D scene", pl.nd);
      require(!pl.hold_depth, where, p + "/hold_depth", "be false in a 2-D scene (3-D only)", "true");
    }
  }

  detail::check_solids(s, tol);
  detail::check_clamps(s, tol);

  const Numerics& n = s.numerics;
  check_enum(n.kernel, "/numerics/kernel");
  check_in(n.h_over_dx, 1.0, 3.0, "/numerics/h_over_dx");
  check_enum(n.eos.type, "/numerics/eos/type");
  require_positive(n.eos.rho0, where, "/numerics/eos/rho0");
  if (n.eos.type == EosType::tait) check_in(n.eos.gamma, 1.0, 10.0, "/numerics/eos/gamma");
  if (n.eos.c0)
    require_positive(*n.eos.c0, where, "/numerics/eos/c0");
  else
    require(std::hypot(s.gravity[0], s.gravity[1], s.gravity_depth) > 0.0, where, "/numerics/eos/c0",
            "be given when gravity is zero (auto uses 10 sqrt(2 g H))", "\"auto\"");
  check_enum(n.viscosity, "/numerics/viscosity/model");
  require_non_negative(n.alpha, where, "/numerics/viscosity/alpha");
  require_non_negative(n.beta, where, "/numerics/viscosity/beta");
  if (n.viscosity == ViscosityModel::laminar) require_positive(n.nu, where, "/numerics/viscosity/nu");
  check_in(n.xsph_eps, 0.0, 1.0, "/numerics/xsph_eps");
  check_in(n.delta, 0.0, 1.0, "/numerics/delta");
  check_enum(n.fluid_integrator, "/numerics/fluid_integrator");
  check_enum(n.wall_model, "/numerics/wall_model");
  check_enum(n.structure.type, "/numerics/structure/type");
  check_in(n.structure.theta, 1.0, 2.0, "/numerics/structure/theta");
  check_in(n.structure.gamma, 0.5, 1.0, "/numerics/structure/gamma");
  require(std::isfinite(n.structure.beta) && n.structure.beta > 0.0 && n.structure.beta <= 0.5, where,
          "/numerics/structure/beta", "be in (0, 0.5]", n.structure.beta);
  require(n.structure.substeps >= 1 && n.structure.substeps <= 1000, where, "/numerics/structure/substeps",
          "be in [1, 1000]", n.structure.substeps);
  if (s.tank.structure_walls && !s.plates.empty()) {
    require(n.structure.type != StructureIntegrator::central_difference, where, "/tank/structure_walls",
            "be false with /numerics/structure/type \"central_difference\" (the penalty walls need an implicit "
            "integrator: Wilson-theta, or Newmark with gamma > 0.5)",
            "true");
    require(n.structure.type != StructureIntegrator::newmark || n.structure.gamma > 0.5, where, "/tank/structure_walls",
            cat("be false with Newmark gamma = ", n.structure.gamma,
                " (average acceleration gains energy at the penalty walls: use gamma > 0.5, e.g. 0.6, or Wilson-theta)"),
            "true");
  }
  if (n.dt) {
    require_positive(*n.dt, where, "/numerics/dt");
    require(*n.dt <= n.end_time, where, "/numerics/dt", cat("be <= end_time = ", n.end_time, " s"), *n.dt);
  }
  require(std::isfinite(n.cfl) && n.cfl > 0.0 && n.cfl <= 1.0, where, "/numerics/cfl", "be in (0, 1]", n.cfl);
  require_positive(n.end_time, where, "/numerics/end_time");

  check_enum(s.coupling.type, "/coupling/type");
  require(std::isfinite(s.coupling.radius_over_dx) && s.coupling.radius_over_dx > 0.0 &&
              s.coupling.radius_over_dx <= 2.0,
          where, "/coupling/radius_over_dx", "be in (0, 2]", s.coupling.radius_over_dx);
  require(s.coupling.max_iterations >= 1 && s.coupling.max_iterations <= 1000, where, "/coupling/max_iterations",
          "be in [1, 1000]", s.coupling.max_iterations);

  if (three)
    require(s.probes.pressure_depth.size() == s.probes.pressure.size(), where, "/probes/pressure",
            "give each probe its depth (y) in a 3-D scene",
            cat(s.probes.pressure_depth.size(), " depths for ", s.probes.pressure.size(), " probes"));
  else
    require(s.probes.pressure_depth.empty(), where, "/probes/pressure", "give points [x, y] in a 2-D scene",
            cat(s.probes.pressure_depth.size(), " depths"));
  for (std::size_t k = 0; k < s.probes.pressure.size(); ++k) {
    const Point& q = s.probes.pressure[k];
    bool in = std::isfinite(q[0]) && std::isfinite(q[1]) && q[0] >= -tol && q[0] <= s.tank.width + tol &&
              q[1] >= -tol && q[1] <= s.tank.height + tol;
    if (three) {
      const double d = s.probes.pressure_depth[k];
      in = in && std::isfinite(d) && d >= -tol && d <= s.tank.depth + tol;
    }
    require(in, where, cat("/probes/pressure/", k), cat("lie inside the tank ", detail::tank_text(s.tank, dim)),
            three ? cat("[", q[0], ", ", s.probes.pressure_depth[k], ", ", q[1], "]") : cat("[", q[0], ", ", q[1], "]"));
  }
  {
    const PressureSensor& ps = s.probes.sensor;
    require(std::isfinite(ps.diameter) && ps.diameter >= 0.0, where, "/probes/sensor/diameter", "be finite and >= 0 (m)",
            ps.diameter);
    require(ps.face_points >= 1 && ps.face_points <= 64, where, "/probes/sensor/face_points", "be in [1, 64]",
            ps.face_points);
    require(std::isfinite(ps.min_support) && ps.min_support >= 0.0 && ps.min_support < 1.0, where,
            "/probes/sensor/min_support", "be in [0, 1)", ps.min_support);
    check_enum(ps.tension, "/probes/sensor/tension");
    if (ps.diameter > 0.0)
      for (std::size_t k = 0; k < s.probes.pressure.size(); ++k) {
        const Point& q = s.probes.pressure[k];
        const Edges& w = s.tank.walls;
        const bool on = (w.left && std::abs(q[0]) <= tol) || (w.right && std::abs(q[0] - s.tank.width) <= tol) ||
                        (w.bottom && std::abs(q[1]) <= tol) || (w.top && std::abs(q[1] - s.tank.height) <= tol);
        require(on, where, cat("/probes/pressure/", k),
                cat("lie on a solid wall when /probes/sensor/diameter > 0 (a sensing face sits on a wall)"),
                cat("[", q[0], ", ", q[1], "]"));
        const bool vertical_wall = (w.left && std::abs(q[0]) <= tol) || (w.right && std::abs(q[0] - s.tank.width) <= tol);
        const double along = vertical_wall ? q[1] : q[0], extent = vertical_wall ? s.tank.height : s.tank.width;
        require(along - ps.diameter / 2 >= -tol && along + ps.diameter / 2 <= extent + tol, where,
                cat("/probes/pressure/", k), cat("keep the sensing face (diameter ", ps.diameter, " m) inside the tank"),
                cat("[", q[0], ", ", q[1], "]"));
      }
  }
  require(!s.probes.plate_tip || !s.plates.empty(), where, "/probes/plate_tip", "be false when there is no plate",
          "true");
  for (std::size_t k = 0; k < s.probes.water_gauges.size(); ++k)
    check_in(s.probes.water_gauges[k], 0.0, s.tank.width, cat("/probes/water_gauges/", k));
  require_positive(s.probes.rate_hz, where, "/probes/rate_hz");

  require_non_negative(s.output.frames_per_second, where, "/output/frames_per_second");
  detail::check_relative_folder(s.output.fluid_folder, "/output/fluid_folder");
  detail::check_relative_folder(s.output.structure_folder, "/output/structure_folder");
  require(s.output.fluid_folder != s.output.structure_folder, where, "/output/structure_folder",
          "differ from /output/fluid_folder", s.output.structure_folder);

  if (s.quick.dx) require_positive(*s.quick.dx, where, "/quick/dx");
  require_positive(s.quick.end_time, where, "/quick/end_time");
  if (s.quick.dt) {
    require_positive(*s.quick.dt, where, "/quick/dt");
    require(n.dt.has_value(), where, "/quick/dt", "not be given when /numerics/dt is \"adaptive\"", *s.quick.dt);
  }
}

/// The `--quick` form of a scene: `dx` replaced by `quick.dx` (default 2.5 × dx)
/// and the end time by `quick.end_time` (never longer than the full run), the
/// time step by `quick.dt` when given; the plate meshes are kept. Validates the result (throws `std::invalid_argument`).
[[nodiscard]] inline Scene quick_version(const Scene& s) {
  Scene q = s;
  q.dx = s.quick.dx ? *s.quick.dx : 2.5 * s.dx;
  q.numerics.end_time = std::min(s.quick.end_time, s.numerics.end_time);
  if (s.quick.dt) q.numerics.dt = *s.quick.dt;
  if (q.numerics.dt && *q.numerics.dt > q.numerics.end_time) q.numerics.dt = q.numerics.end_time;
  validate(q);
  return q;
}

/// Sound speed the scene asks for, m/s: `numerics.eos.c0`, or when it is empty
/// `10·√(2 |g| H)` with `H` the highest water surface (paper: Mach ≤ 0.1).
[[nodiscard]] inline double sound_speed(const Scene& s) {
  if (s.numerics.eos.c0) return *s.numerics.eos.c0;
  double h = 0.0;
  for (const Rect& w : s.water) h = std::max(h, w.y1());
  const double g = std::hypot(s.gravity[0], s.gravity[1], s.gravity_depth);
  return 10.0 * std::sqrt(2.0 * g * h);
}

}  // namespace sphfem::scenes
