// The coupling API: re-solvable steps, compliance against a finite difference,
// boundary segments with outward normals.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <sphfem/fem.hpp>
#include <sphfem/scenes/paper.hpp>

using S = sphfem::Space2d;
using sphfem::Index;
namespace fem = sphfem::fem;
using VectorX = Eigen::VectorXd;

namespace {
// The paper's 10 mm plate, clamped at the bottom, with its base at the origin.
fem::Structure<S, fem::Q4Eas<S>> plate(bool nonlinear = true) {
  sphfem::scenes::Plate spec = sphfem::scenes::paper_plate();
  spec.shape.x0 = 0;
  const fem::Rectangle<S> r = sphfem::scenes::plate_rectangle<S>(spec);
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::bottom));
  return {fem::make_rectangle(r), sphfem::scenes::plate_material<S>(spec), c, {.nonlinear = nonlinear}};
}
// Its damping: 12 % on modes 1 and 2.
const fem::RayleighModal damping = sphfem::scenes::plate_damping(sphfem::scenes::paper_plate());
}  // namespace

TEST_CASE_TEMPLATE("compliance equals the finite difference of solve_step", I, fem::WilsonTheta, fem::Newmark) {
  fem::Solver<S, fem::Q4Eas<S>, I, fem::RayleighModal> solver(plate(), I{}, damping,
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

TEST_CASE_TEMPLATE("compliance_columns equals compliance of each unit load", I, fem::WilsonTheta, fem::Newmark) {
  // A loaded, deformed plate (nonlinear: the factor is the current tangent's), the
  // dofs of its left face in an arbitrary order, a clamped dof among them, and both
  // the serial (< 16 columns) and the parallel blocked solve.
  fem::Solver<S, fem::Q4Eas<S>, I, fem::RayleighModal> solver(plate(), I{}, damping);
  VectorX f = VectorX::Zero(solver.num_dofs());
  f[2 * solver.nearest_node({0.01, 0.1})] = -20;
  for (int n = 0; n < 5; ++n) solver.step(1e-3, f);
  solver.begin_step(1e-3);
  (void)solver.solve_step(f);
  std::vector<Index> face;
  for (int j = 30; j >= 0; j -= 2) face.push_back(2 * solver.nearest_node({0, 0.1 * j / 30}) + (j % 4 ? 1 : 0));
  face.push_back(2 * solver.nearest_node({0.01, 0.1}));
  for (const std::size_t m : {face.size(), std::size_t(5)}) {
    const std::vector<Index> dofs(face.begin(), face.begin() + static_cast<std::ptrdiff_t>(m));
    CAPTURE(m);
    const Eigen::MatrixXd block = solver.compliance_columns(dofs);
    REQUIRE(block.rows() == solver.num_dofs());
    REQUIRE(block.cols() == static_cast<Index>(m));
    double worst = 0, scale = 0;
    for (std::size_t j = 0; j < m; ++j) {
      VectorX e = VectorX::Zero(solver.num_dofs());
      e[dofs[j]] = 1;
      const VectorX c = solver.compliance(e);
      worst = std::max(worst, (block.col(static_cast<Index>(j)) - c).cwiseAbs().maxCoeff());
      scale = std::max(scale, c.cwiseAbs().maxCoeff());
    }
    MESSAGE("max |block - compliance| = ", worst, " (largest entry ", scale, " m/N)");
    CHECK(scale > 0);
    CHECK(worst <= 1e-13 * scale);
  }
  // compliance_block: contact-like loads (two neighbouring face nodes, weights
  // 1 − ξ and ξ along a slanted normal), 20 of them (the two-thread path) and 3.
  for (const Index m : {Index(20), Index(3)}) {
    Eigen::MatrixXd F = Eigen::MatrixXd::Zero(solver.num_dofs(), m);
    for (Index j = 0; j < m; ++j) {
      const Index a = solver.nearest_node({0, 0.1 * double(j % 30) / 30}), b = solver.nearest_node({0, 0.1 * double(j % 30 + 1) / 30});
      const double xi = 0.1 + 0.8 * double(j) / double(m), nx = -0.99, ny = 0.14;
      F(2 * a, j) = (1 - xi) * nx, F(2 * a + 1, j) = (1 - xi) * ny, F(2 * b, j) = xi * nx, F(2 * b + 1, j) = xi * ny;
    }
    CAPTURE(m);
    const Eigen::MatrixXd R = solver.compliance_block(F);
    REQUIRE(R.rows() == solver.num_dofs());
    REQUIRE(R.cols() == m);
    double worst = 0, scale = 0;
    for (Index j = 0; j < m; ++j) {
      const VectorX c = solver.compliance(F.col(j));
      worst = std::max(worst, (R.col(j) - c).cwiseAbs().maxCoeff());
      scale = std::max(scale, c.cwiseAbs().maxCoeff());
    }
    MESSAGE("compliance_block: max |block - compliance| = ", worst, " (largest entry ", scale, " m)");
    CHECK(scale > 0);
    CHECK(worst <= 1e-13 * scale);
  }
  CHECK_THROWS_WITH_AS((void)solver.compliance_block(Eigen::MatrixXd::Zero(3, 1)),
                       doctest::Contains("fem::Solver::compliance_block: df.rows() must equal num_dofs() = "),
                       std::invalid_argument);
  // The clamped dof at the foot of the face (j = 0) has a zero column.
  const Eigen::MatrixXd block = solver.compliance_columns({2 * solver.nearest_node({0, 0})});
  CHECK(block.norm() == 0);
  CHECK_THROWS_WITH_AS((void)solver.compliance_columns({solver.num_dofs()}),
                       doctest::Contains("fem::Solver::compliance_columns: dof must lie in [0, "), std::invalid_argument);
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
  CHECK(solver.compliance_columns({0, 1, 7}).norm() == 0);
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
