// Rigid walls for the structure's nodes (Structure::set_walls): the penalty's force,
// energy and tangent are consistent (finite differences), a cantilever falling onto
// the floor rests on it without gaining energy under the damped integrators, and bad
// walls (or an integrator that would pump energy into them) are refused before any work.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <sphfem/fem.hpp>

using S = sphfem::Space2d;
using V = S::Vector;
using sphfem::Index;
namespace fem = sphfem::fem;
using VectorX = Eigen::VectorXd;
using Eas = fem::Q4Eas<S>;

namespace {

constexpr double kE = 1e7;

// A horizontal cantilever clamped at its left end, its lower face `gap` above the
// floor y = 0 (m, Pa).
struct Beam {
  double gap = 0.001, length = 0.2, thickness = 0.01, E = kE;
  Index nx = 20, ny = 2;
  bool nonlinear = true;
};
fem::Structure<S, Eas> cantilever(const Beam& b) {
  fem::Rectangle<S> r{.origin = V(0, b.gap), .width = b.length, .height = b.thickness, .nx = b.nx, .ny = b.ny};
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::left));
  return {fem::make_rectangle(r), {.E = b.E, .nu = 0.3, .rho = 1000}, c, {.nonlinear = b.nonlinear}};
}
fem::RigidWalls<S> floor_only() {
  fem::RigidWalls<S> w{.box = sphfem::Box<S>{V(-1, 0), V(1, 1)}};
  w.walls[2] = true;  // y = 0
  return w;
}
// The tangent at `u` against central differences of the reduced force along a fixed
// direction: max |FD − K d| / max |K d|.
double tangent_error(const fem::Structure<S, Eas>& st, const VectorX& u) {
  Eigen::SparseMatrix<double> K = st.pattern();
  VectorX f;
  double w = 0;
  REQUIRE(!st.assemble<true>(u, f, w, &K));
  VectorX dir = VectorX::Zero(st.num_free());
  for (Index i = 0; i < dir.size(); ++i) dir[i] = std::sin(0.7 * static_cast<double>(i) + 0.3);
  const double h = 1e-7;
  const VectorX full_dir = st.expand(dir, VectorX::Zero(st.num_dofs()));
  VectorX fp, fm;
  st.assemble<false>(u + h * full_dir, fp, w, nullptr);
  st.assemble<false>(u - h * full_dir, fm, w, nullptr);
  const VectorX fd = st.restrict(VectorX((fp - fm) / (2 * h)));
  const VectorX kd = K * dir;
  return (fd - kd).cwiseAbs().maxCoeff() / kd.cwiseAbs().maxCoeff();
}
double lowest_node(const fem::Structure<S, Eas>& st, const VectorX& u) {
  double y = 1e300;
  for (Index n = 0; n < st.mesh().num_nodes(); ++n) y = std::min(y, st.mesh().node(n)[1] + u[2 * n + 1]);
  return y;
}

}  // namespace

TEST_CASE("Walls: the penalty adds k g to the force and k g^2 / 2 to the energy of each node behind a wall; the tangent is their derivative") {
  const fem::Structure<S, Eas> plain = cantilever({.gap = 0.002});
  fem::Structure<S, Eas> walled = plain;
  walled.set_walls(floor_only());
  // Bend the beam down so its far end sinks 3 mm below the floor.
  VectorX u = VectorX::Zero(plain.num_dofs());
  for (Index n = 0; n < plain.mesh().num_nodes(); ++n) {
    const double s = plain.mesh().node(n)[0] / 0.2;
    u[2 * n + 1] = -0.005 * s * s;
  }
  VectorX f0, f1;
  double w0 = 0, w1 = 0;
  REQUIRE(!plain.assemble<false>(u, f0, w0, nullptr));
  REQUIRE(!walled.assemble<false>(u, f1, w1, nullptr));
  const double k = 1e3 * kE;
  double expected_energy = 0;
  Index behind = 0;
  for (Index n = 0; n < plain.mesh().num_nodes(); ++n) {
    const double y = plain.mesh().node(n)[1] + u[2 * n + 1];
    const double g = std::max(0.0, -y);
    if (g > 0) ++behind;
    expected_energy += k * g * g / 2;
    CHECK(f1[2 * n + 1] - f0[2 * n + 1] == doctest::Approx(-k * g).scale(k * 1e-3));
    CHECK(f1[2 * n] == doctest::Approx(f0[2 * n]).scale(1e-9));
  }
  REQUIRE(behind > 0);
  CHECK(w1 - w0 == doctest::Approx(expected_energy).epsilon(1e-9));

  const double err = tangent_error(walled, u);
  MESSAGE("tangent vs central differences: ", err, " of |K d|");
  CHECK(err < 1e-6);
}

TEST_CASE("Walls: a cantilever falling onto the floor rests on it and gains no energy (Newmark gamma = 0.6, Wilson-theta)") {
  // E = 1e5 Pa, 0.1 m long, 20 mm thick, 5 mm above the floor: under gravity the free
  // cantilever would sag about 37 mm at the tip (q L^4 / 8 E I), seven times its gap.
  const Beam beam{.gap = 0.005, .length = 0.1, .thickness = 0.02, .E = 1e5, .nx = 20, .ny = 4};
  auto run = [&](auto&& solver, double dt, int steps) {
    const VectorX f = solver.structure().body_force(V(0, -9.81));
    double lowest = 1e300;
    for (int n = 0; n < steps; ++n) {
      solver.step(dt, f);
      lowest = std::min(lowest, lowest_node(solver.structure(), solver.displacement()));
    }
    const fem::Energy e = solver.energy();
    return std::array<double, 3>{lowest, e.kinetic + e.strain - e.external_work, e.external_work};
  };
  fem::Structure<S, Eas> st = cantilever(beam);
  st.set_walls(floor_only());
  for (const double dt : {2e-4, 1e-4, 5e-5}) {
    const int steps = static_cast<int>(0.5 / dt);
    const auto nm = run(fem::Solver<S, Eas, fem::Newmark>(st, fem::Newmark{.beta = 0.3025, .gamma = 0.6}), dt, steps);
    const auto wt = run(fem::Solver<S, Eas, fem::WilsonTheta>(st), dt, steps);
    MESSAGE("dt = ", dt, " s, 0.5 s: Newmark 0.6 lowest node ", nm[0], " m, energy - work ", nm[1] / nm[2],
            " of the work; Wilson-theta ", wt[0], " m, ", wt[1] / wt[2]);
    for (const auto& r : {nm, wt}) {
      CHECK(r[0] < 0);      // it reaches the floor
      CHECK(r[0] > -1e-4);  // and sinks less than 0.5 % of its thickness into it
    }
    CHECK(nm[1] <= 0.01 * nm[2]);  // no energy gain beyond 1 % of the work done
    CHECK(wt[1] <= 0.1 * wt[2]);   // Wilson-theta: +6 % at dt = 5e-5 s, dissipative otherwise
  }
  // Without the walls the same beam goes through the floor.
  fem::Solver<S, Eas, fem::WilsonTheta> free(cantilever(beam));
  const VectorX f = free.structure().body_force(V(0, -9.81));
  for (int n = 0; n < 1000; ++n) free.step(2e-4, f);
  CHECK(lowest_node(free.structure(), free.displacement()) < -0.01);
}

TEST_CASE("Walls: bad walls, a linear structure, a node outside and an explicit integrator are refused with the rule") {
  fem::Structure<S, Eas> st = cantilever({.gap = 0.001});
  auto message = [&](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  fem::RigidWalls<S> bad = floor_only();
  bad.stiffness_factor = -1;
  CHECK(message([&] { st.set_walls(bad); }).find("fem::RigidWalls: stiffness_factor must be finite and > 0 (got -1)") !=
        std::string::npos);
  fem::RigidWalls<S> high = floor_only();
  high.box.lo[1] = 0.005;  // the floor above the beam's lower face
  CHECK(message([&] { st.set_walls(high); }).find("fem::Structure::set_walls: node 0 must be inside the walls") !=
        std::string::npos);
  fem::Structure<S, Eas> linear = cantilever({.gap = 0.001, .nx = 4, .ny = 1, .nonlinear = false});
  CHECK(message([&] { linear.set_walls(floor_only()); }).find("options.nonlinear must be") != std::string::npos);
  st.set_walls(floor_only());
  CHECK(message([&] { fem::Solver<S, Eas, fem::CentralDifference> x(st); }).find("fem::Solver: structure.walls() must be unset") !=
        std::string::npos);
  CHECK(message([&] { fem::Solver<S, Eas, fem::Newmark> x(st); }).find("fem::Solver: Newmark gamma with walls must be > 0.5") !=
        std::string::npos);
}

namespace {
// No planar wall, and one rigid solid whose top face is a slope from (x0, y0) down
// to (0.3, y1), solid below it.
fem::RigidWalls<S> slope_only(double x0, double y0, double y1) {
  fem::RigidWalls<S> w{.box = sphfem::Box<S>{V(-1, -1), V(1, 1)}};
  w.solids.push_back(sphfem::Polygon<S>{.vertices = {V(x0, -0.5), V(0.3, -0.5), V(0.3, y1), V(x0, y0)}});
  return w;
}
}  // namespace

TEST_CASE("Walls: a rigid solid pushes a node inside it out along the nearest edge's normal; force, energy and tangent agree") {
  const fem::Structure<S, Eas> plain = cantilever({.gap = 0.002});
  fem::Structure<S, Eas> walled = plain;
  // The slope's face, of slope -0.1, runs off the nodes' lattice (no node on the
  // boundary, where the penalty has a kink): the bent beam's far end enters it.
  const double x0 = 0.1037, y0 = -0.0007, y1 = y0 - 0.1 * (0.3 - x0);
  walled.set_walls(slope_only(x0, y0, y1));
  VectorX u = VectorX::Zero(plain.num_dofs());
  for (Index n = 0; n < plain.mesh().num_nodes(); ++n) {
    const double s = plain.mesh().node(n)[0] / 0.2;
    u[2 * n + 1] = -0.015 * s * s;
  }
  VectorX f0, f1;
  double w0 = 0, w1 = 0;
  REQUIRE(!plain.assemble<false>(u, f0, w0, nullptr));
  REQUIRE(!walled.assemble<false>(u, f1, w1, nullptr));
  const double k = 1e3 * kE;
  const V normal = V(0.1, 1.0).normalized();  // the face's outward normal
  double expected_energy = 0;
  Index inside = 0;
  for (Index n = 0; n < plain.mesh().num_nodes(); ++n) {
    const V x = plain.mesh().node(n) + u.segment<2>(2 * n);
    // Depth below the face (nearer to it than to the solid's other sides here).
    const double g = x[0] > x0 ? std::max(0.0, -(x - V(x0, y0)).dot(normal)) : 0.0;
    if (g > 0) ++inside;
    expected_energy += k * g * g / 2;
    const V df = f1.segment<2>(2 * n) - f0.segment<2>(2 * n);
    CHECK(df[0] == doctest::Approx(-k * g * normal[0]).scale(k * 1e-6));
    CHECK(df[1] == doctest::Approx(-k * g * normal[1]).scale(k * 1e-6));
  }
  REQUIRE(inside > 0);
  CHECK(w1 - w0 == doctest::Approx(expected_energy).epsilon(1e-9));

  const double err = tangent_error(walled, u);
  MESSAGE(inside, " nodes inside the slope; tangent vs central differences: ", err, " of |K d|");
  CHECK(err < 1e-6);
}

TEST_CASE("Walls: a cantilever falling onto a rigid slope rests on it; Wilson-theta gains under 10 % of the work done") {
  const Beam beam{.gap = 0.005, .length = 0.1, .thickness = 0.02, .E = 1e5, .nx = 20, .ny = 4};
  fem::Structure<S, Eas> st = cantilever(beam);
  // A slope under the beam's far half, from 1 mm below its face at x = 0.05 to 11 mm below at x = 0.1.
  fem::RigidWalls<S> w{.box = sphfem::Box<S>{V(-1, -1), V(1, 1)}};
  w.solids.push_back(sphfem::Polygon<S>{.vertices = {V(0.05, -0.5), V(0.15, -0.5), V(0.15, -0.016), V(0.05, 0.004)}});
  st.set_walls(w);
  const auto& slope = st.walls()->solids.front();
  fem::Solver<S, Eas, fem::WilsonTheta> solver(st);
  const VectorX f = solver.structure().body_force(V(0, -9.81));
  double deepest = 0;
  for (int n = 0; n < 2500; ++n) {
    solver.step(2e-4, f);
    for (Index k = 0; k < st.mesh().num_nodes(); ++k) {
      const V x = solver.node_position(k);
      if (slope.contains(x)) deepest = std::max(deepest, slope.boundary_distance(x));
    }
  }
  const fem::Energy e = solver.energy();
  const V tip = solver.node_position(st.mesh().num_nodes() - 1);
  MESSAGE("0.5 s: deepest node inside the slope ", deepest, " m; tip at (", tip[0], ", ", tip[1],
          "); energy - work ", (e.kinetic + e.strain - e.external_work) / e.external_work, " of the work");
  // It reaches the slope (the free beam would sag 37 mm) and rests on it, sinking
  // less than 1 % of its thickness at the impact of its corner; it gains less energy
  // than Wilson-theta does at the floor (under 10 % of the work done).
  CHECK(deepest > 0);
  CHECK(deepest < 2e-4);
  CHECK(tip[1] > -0.016);
  CHECK(e.kinetic + e.strain - e.external_work <= 0.1 * e.external_work);
  // A node inside a solid at the start is refused.
  fem::Structure<S, Eas> st2 = cantilever(beam);
  fem::RigidWalls<S> into = w;
  into.solids.front().vertices.back() = V(0.05, 0.01);
  try {
    st2.set_walls(into);
    FAIL("no exception");
  } catch (const std::invalid_argument& ex) {
    CHECK(std::string(ex.what()).find("fem::Structure::set_walls: node ") != std::string::npos);
    CHECK(std::string(ex.what()).find("must lie outside solids[0]") != std::string::npos);
  }
}
