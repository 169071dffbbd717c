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

  // Tangent against central differences of the reduced force along a direction.
  Eigen::SparseMatrix<double> K = walled.pattern();
  VectorX f;
  double w = 0;
  REQUIRE(!walled.assemble<true>(u, f, w, &K));
  VectorX dir = VectorX::Zero(walled.num_free());
  for (Index i = 0; i < dir.size(); ++i) dir[i] = std::sin(0.7 * static_cast<double>(i) + 0.3);
  const double h = 1e-7;
  const VectorX full_dir = walled.expand(dir, VectorX::Zero(walled.num_dofs()));
  VectorX fp, fm;
  walled.assemble<false>(u + h * full_dir, fp, w, nullptr);
  walled.assemble<false>(u - h * full_dir, fm, w, nullptr);
  const VectorX fd = walled.restrict(VectorX((fp - fm) / (2 * h)));
  const VectorX kd = K * dir;
  const double err = (fd - kd).cwiseAbs().maxCoeff() / kd.cwiseAbs().maxCoeff();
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
