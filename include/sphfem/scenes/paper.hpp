#pragma once
/// \file
/// The paper's rubber plate (plate 2 of Table 1, METHOD.md §4) for the tests,
/// benchmarks and examples that build it: 10 mm × 100 mm, 4 × 30 Q4-EAS elements,
/// E = 5 MPa, ν = 0.45, ρ = 1300 kg/m³, ζ = 12 % on modes 1 and 2. A program that
/// varies the plate (another origin, a coarser mesh, a stiffer material) starts
/// from `paper_plate()` and overrides those fields, so what it changes stays
/// visible next to what it keeps.
///
/// The plate is a `scenes::Plate` (the scene format's plate, scene.hpp, whose
/// defaults carry the same geometry and material), so the scene builders
/// (build.hpp) take it as it is; `plate_rectangle`, `plate_material` and
/// `plate_damping` turn it into the FEM pieces for programs that assemble a
/// `fem::Structure` by hand.

#include <sphfem/core/error.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/fem/damping/rayleigh.hpp>
#include <sphfem/fem/material.hpp>
#include <sphfem/fem/mesh.hpp>
#include <sphfem/scenes/scene.hpp>

namespace sphfem::scenes {

/// The paper's fixed time step for the plate and the coupled scene, s. Wilson-θ
/// (θ = 1.42, the `fem::WilsonTheta` default) has no stability limit; the fluid's
/// CFL and force limits at the paper's dx = 2 mm allow this step.
inline constexpr double paper_dt = 2e-5;

/// The paper's 10 mm rubber plate: 0.01 m thick and 0.1 m high, standing on the
/// tank floor centred at x = 0.4 m (x ∈ [0.395, 0.405] m of the paper's 0.8 m tank),
/// clamped along its base, meshed 4 × 30 (through the thickness × along the
/// height) with enhanced-strain quads in plane strain; St Venant–Kirchhoff with
/// E = 5 MPa, ν = 0.45 (the paper gives no ν; rubber is nearly incompressible) and
/// ρ = 1300 kg/m³; Rayleigh damping of ζ = 12 % fitted on modes 1 and 2. Throws nothing.
[[nodiscard]] inline Plate paper_plate() {
  // The scene format's plate defaults are this plate (scene.hpp), except the
  // damping: a scene file that names none runs undamped.
  Plate p;
  p.damping = {.type = DampingType::zeta, .zeta = 0.12, .mode_i = 1, .mode_j = 2};
  return p;
}

/// The plate's rectangle for `fem::make_rectangle`: lower-left corner `(x0, y0)`,
/// width, height, m, and `nx × ny` elements, unrotated. Checks nothing itself;
/// `fem::make_rectangle` throws `std::invalid_argument` on a size <= 0 or a count < 1.
template <SpaceLike S>
  requires(S::dim == 2)
[[nodiscard]] fem::Rectangle<S> plate_rectangle(const Plate& p) {
  using Scalar = typename S::Scalar;
  return {.origin = typename S::Vector(Scalar(p.shape.x0), Scalar(p.shape.y0)),
          .width = Scalar(p.shape.width),
          .height = Scalar(p.shape.height),
          .nx = p.nx,
          .ny = p.ny};
}

/// The plate's St Venant–Kirchhoff material: E (Pa), ν, ρ (kg/m³), 1 m out of
/// plane (forces and energies per metre of depth) and the plate's plane model.
/// Checks nothing itself; `fem::Structure` throws `std::invalid_argument` on
/// E <= 0, ν outside (-1, 0.5) or ρ <= 0.
template <SpaceLike S>
[[nodiscard]] fem::StVenantKirchhoff<S> plate_material(const Plate& p) {
  using Scalar = typename S::Scalar;
  return {.E = Scalar(p.material.E), .nu = Scalar(p.material.nu), .rho = Scalar(p.material.rho), .thickness = 1,
          .plane = p.plane == PlaneModel::strain ? fem::Plane::strain : fem::Plane::stress};
}

/// The plate's damping as the `fem::RayleighModal` policy: ζ on modes i and j,
/// fitted to the clamped plate's own frequencies when the solver is built.
/// Throws `std::invalid_argument` unless the damping is given as a ratio ζ
/// (`DampingType::zeta`); the policy itself checks ζ >= 0 and the modes.
[[nodiscard]] inline fem::RayleighModal plate_damping(const Plate& p) {
  require(p.damping.type == DampingType::zeta, "scenes::plate_damping", "damping type",
          "be zeta (a ratio on two modes)", to_string(p.damping.type));
  return {.zeta = p.damping.zeta, .mode_i = p.damping.mode_i, .mode_j = p.damping.mode_j};
}

}  // namespace sphfem::scenes
