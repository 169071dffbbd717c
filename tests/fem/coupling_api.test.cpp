// The coupling API: re-solvable steps, compliance against a finite difference,
// boundary segments with outward normals.
#include <doctest/doctest.h>

#include <cmath>

#include <sphfem/fem.hpp>

using S = sphfem::Space2d;
using sphfem::Index;
namespace fem = sphfem::fem;
using VectorX = Eigen::VectorXd;

namespace {
// The paper's 10 mm plate, clamped at the bottom: 4 x 30 Q4Eas.
fem::Structure<S, fem::Q4Eas<S>> plate(bool nonlinear = true) {
  fem::Rectangle<S> r{.origin = {0, 0}, .width = 0.01, .height = 0.1, .nx = 4, .ny = 30};
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::bottom));
  return {fem::make_rectangle(r), {.E = 5e6, .nu = 0.45, .rho = 1300}, c, {.nonlinear = nonlinear}};
}
}  // namespace

TEST_CASE_TEMPLATE("compliance equals the finite difference of solve_step", I, fem::WilsonTheta, fem::Newmark) {
  fem::Solver<S, fem::Q4Eas<S>, I, fem::RayleighModal> solver(plate(), I{}, fem::RayleighModal{.zeta = 0.12},
                                                               {.newton = {.force_tol = 1e-12, .displacement_tol = 1e-12}});
  const Index tip = solver.nearest_node({0.01, 0.1});
  VectorX f = VectorX::Zero(solver.num_dofs());
  f[2 * tip] = 20;  // N per metre depth
  const double dt = 1e-3;
  for (int n = 0; n < 5; ++n) solver.step(dt, f);
  solver.begin_step(dt);
  const VectorX u0 = solver.solve_step(f);
  VectorX df = VectorX::Zero(solver.num_dofs());
  df[2 * tip] = 1e-3;
  df[2 * tip + 1] = -2e-3;
  const VectorX u1 = solver.solve_step(f + df);
  const VectorX fd = u1 - u0;
  const VectorX lin = solver.compliance(df);
  MESSAGE("|fd| = ", fd.norm(), ", |fd - compliance| / |fd| = ", (fd - lin).norm() / fd.norm());
  CHECK((fd - lin).norm() <= 1e-4 * fd.norm());
  // Re-solving with the first load gives the first answer back (same committed start).
  const VectorX u2 = solver.solve_step(f);
  CHECK((u2 - u0).norm() <= 1e-9 * u0.norm());
  // Constrained dofs do not move and have zero compliance.
  const Index base = solver.nearest_node({0, 0});
  CHECK(lin[2 * base] == 0);
  CHECK(u0[2 * base + 1] == 0);
  solver.commit();
  CHECK(solver.step_count() == 6);
  CHECK(solver.time() == doctest::Approx(6 * dt));
}

TEST_CASE("central difference end-of-step displacement ignores the end-of-step load") {
  fem::Solver<S, fem::Q4Eas<S>, fem::CentralDifference> solver(plate());
  VectorX f = VectorX::Zero(solver.num_dofs());
  f[2 * solver.nearest_node({0.01, 0.1})] = 1;
  solver.begin_step(1e-6);
  const VectorX u0 = solver.solve_step(f);
  const VectorX u1 = solver.solve_step(2 * f);
  CHECK((u1 - u0).norm() == 0);
  CHECK(solver.compliance(f).norm() == 0);
}

TEST_CASE("boundary segments run counter-clockwise with outward normals") {
  const auto s = plate();
  const auto& seg = s.mesh().boundary_segments();
  CHECK(seg.size() == 2 * (4 + 30));
  double signed_area = 0;
  const S::Vector centre(0.005, 0.05);
  for (std::size_t k = 0; k < seg.size(); ++k) {
    CHECK(seg[k].b == seg[(k + 1) % seg.size()].a);  // chained loop
    const S::Vector xa = s.mesh().node(seg[k].a), xb = s.mesh().node(seg[k].b);
    const S::Vector t = (xb - xa).normalized();
    const S::Vector n(t.y(), -t.x());
    CHECK(n.dot(0.5 * (xa + xb) - centre) > 0);  // the convex plate: outward = away from the centre
    signed_area += 0.5 * (xa.x() * xb.y() - xb.x() * xa.y());
  }
  CHECK(signed_area == doctest::Approx(0.01 * 0.1));
}
