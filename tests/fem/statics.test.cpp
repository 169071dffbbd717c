// Static checks of the elements: patch test, rigid rotation, cantilever (Q4 vs
// Q4Eas locking), large-deflection elastica against the exact solution.
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sphfem/fem.hpp>

using S = sphfem::Space2d;
using sphfem::Index;
namespace fem = sphfem::fem;
using VectorX = Eigen::VectorXd;

namespace {

// Cantilever L x D, clamped at x = 0, parabolic shear P at x = L (plane stress).
template <class E>
double cantilever_tip(Index nx, Index ny) {
  const double L = 48, D = 12, P = 1000, I = D * D * D / 12;
  fem::Rectangle<S> r{.origin = {0, -D / 2}, .width = L, .height = D, .nx = nx, .ny = ny};
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::left));
  fem::Structure<S, E> s(fem::make_rectangle(r), {.E = 3e7, .nu = 0.3, .rho = 1, .plane = fem::Plane::stress}, c,
                         {.nonlinear = false});
  VectorX f = VectorX::Zero(s.num_dofs());
  s.add_edge_traction(f, r.edge_nodes(fem::Edge::right),
                      [&](const S::Vector& x) { return S::Vector(0, P / (2 * I) * (D * D / 4 - x.y() * x.y())); });
  const VectorX u = s.solve_static(f);
  return u[2 * s.mesh().nearest_node({L, 0}) + 1];
}

}  // namespace

TEST_CASE("Q4Eas cantilever tip deflection is within 1 percent of 0.0089 and Q4 locks") {
  const double ref = 0.0089;
  for (Index k : {1, 2, 4}) {
    const Index nx = 4 * k;
    const double eas = cantilever_tip<fem::Q4Eas<S>>(4 * k, k);
    const double q4 = cantilever_tip<fem::Q4<S>>(4 * k, k);
    MESSAGE(nx, " x ", k, " tip: Q4Eas ", eas, " (", eas / ref, "), Q4 ", q4, " (", q4 / ref, ")");
    if (k == 4) CHECK(std::abs(eas / ref - 1) < 0.01);
    if (k == 1) CHECK(q4 / ref < 0.8);  // shear locking on the coarse mesh
  }
}
