// The paper's plate (include/sphfem/scenes/paper.hpp) is plate 2 of the paper's
// Table 1 (METHOD.md §4), and its FEM pieces carry the same numbers.
#include <doctest/doctest.h>

#include <sphfem/fem.hpp>
#include <sphfem/scenes/paper.hpp>

namespace sc = sphfem::scenes;
namespace fem = sphfem::fem;
using S = sphfem::Space2d;

TEST_CASE("paper_plate is the 10 mm rubber plate of Table 1, clamped at the middle of the tank floor") {
  const sc::Plate p = sc::paper_plate();
  CHECK(p.shape == sc::Rect{.x0 = 0.395, .y0 = 0, .width = 0.01, .height = 0.1});
  CHECK(p.clamped == sc::Edges{.bottom = true});
  CHECK(p.nx == 4);
  CHECK(p.ny == 30);
  CHECK(p.material == sc::Material{.E = 5e6, .nu = 0.45, .rho = 1300});
  CHECK(p.damping == sc::Damping{.type = sc::DampingType::zeta, .zeta = 0.12, .mode_i = 1, .mode_j = 2});
  CHECK(p.element == sc::ElementType::q4_eas);
  CHECK(p.plane == sc::PlaneModel::strain);
  CHECK(sc::paper_dt == 2e-5);
}

TEST_CASE("the paper plate's rectangle, material and damping carry its numbers") {
  sc::Plate p = sc::paper_plate();
  p.shape.x0 = 0.25;  // an override reaches the FEM pieces
  const fem::Rectangle<S> r = sc::plate_rectangle<S>(p);
  CHECK(r.origin == S::Vector(0.25, 0));
  CHECK(r.width == 0.01);
  CHECK(r.height == 0.1);
  CHECK(r.nx == 4);
  CHECK(r.ny == 30);
  CHECK(r.angle == 0);
  const fem::StVenantKirchhoff<S> m = sc::plate_material<S>(p);
  CHECK(m.E == 5e6);
  CHECK(m.nu == 0.45);
  CHECK(m.rho == 1300);
  CHECK(m.thickness == 1);
  CHECK(m.plane == fem::Plane::strain);
  const fem::RayleighModal d = sc::plate_damping(p);
  CHECK(d.zeta == 0.12);
  CHECK(d.mode_i == 1);
  CHECK(d.mode_j == 2);
  const fem::Mesh<S> mesh = fem::make_rectangle(r);
  CHECK(mesh.num_nodes() == 5 * 31);
}

TEST_CASE("plate_damping refuses a plate whose damping is not a ratio on two modes") {
  sc::Plate p = sc::paper_plate();
  p.damping = {};
  CHECK_THROWS_WITH_AS((void)sc::plate_damping(p),
                       "sphfem::scenes::plate_damping: damping type must be zeta (a ratio on two modes) (got none)",
                       std::invalid_argument);
  p.plane = sc::PlaneModel::stress;
  CHECK(sc::plate_material<S>(p).plane == fem::Plane::stress);
}
