// 3-D contact (issue 20, item 2): particles against a hexahedral structure's
// quadrilateral boundary faces. The closest point on planar and warped bilinear
// faces (interior, edges, corners), the boundary faces of a block against its
// surface, the grid search against the every-face search, and a coupled water
// column at rest on a plate clamped on its four edges: action equals reaction
// every step, no particle ends a step inside, and the centre deflection against
// the same plate under a uniform pressure and against Kirchhoff.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <sphfem/contact.hpp>
#include <sphfem/fem.hpp>
#include <sphfem/fem/elements/hex8.hpp>
#include <sphfem/sph.hpp>

using S = sphfem::Space3d;
using V = S::Vector;
using sphfem::Index;
namespace ct = sphfem::contact;
namespace fem = sphfem::fem;
namespace sph = sphfem::sph;
using VectorX = Eigen::VectorXd;
using Positions = Eigen::Matrix<double, 3, Eigen::Dynamic>;

namespace {

ct::FaceGeometry<S> one_face(const Positions& x) {
  ct::FaceGeometry<S> g;
  const std::vector<ct::QuadFace> faces{{{0, 1, 2, 3}}};
  g.build(x, faces);
  return g;
}

Positions unit_square() {
  Positions x(3, 4);
  x << 0, 1, 1, 0,  //
      0, 0, 1, 1,   //
      0, 0, 0, 0;
  return x;
}

std::vector<ct::QuadFace> faces_of(const fem::Mesh<S>& m) {
  std::vector<ct::QuadFace> out;
  for (const auto& f : m.boundary_faces()) out.push_back({f.nodes});
  return out;
}

}  // namespace

TEST_CASE("3-D contact: the closest point of a planar face above it, past an edge and past a corner") {
  const auto g = one_face(unit_square());
  auto near = [&](double x, double y, double z) { return g.signed_feature(0, V(x, y, z)); };
  const auto above = near(0.3, 0.6, 0.2);
  CHECK(above.distance == doctest::Approx(0.2).epsilon(1e-14));
  CHECK(above.xi == doctest::Approx(0.3).epsilon(1e-14));
  CHECK(above.eta == doctest::Approx(0.6).epsilon(1e-14));
  CHECK((above.normal - V(0, 0, 1)).norm() < 1e-14);
  CHECK(!above.edge);
  const auto below = near(0.3, 0.6, -0.1);
  CHECK(below.distance == doctest::Approx(-0.1).epsilon(1e-14));
  CHECK((below.normal - V(0, 0, 1)).norm() < 1e-14);
  const auto past_edge = near(1.3, 0.5, 0.4);  // closest point (1, 0.5, 0), radial normal
  CHECK(past_edge.edge);
  CHECK(past_edge.distance == doctest::Approx(0.5).epsilon(1e-14));
  CHECK(past_edge.xi == 1.0);
  CHECK(past_edge.eta == doctest::Approx(0.5).epsilon(1e-14));
  CHECK((past_edge.normal - V(0.6, 0, 0.8)).norm() < 1e-14);
  const auto past_corner = near(-0.3, -0.4, 0.0);  // in the face's plane: outward
  CHECK(past_corner.edge);
  CHECK(past_corner.distance == doctest::Approx(0.5).epsilon(1e-14));
  CHECK(past_corner.xi == 0.0);
  CHECK(past_corner.eta == 0.0);
  CHECK((past_corner.normal - V(-0.6, -0.8, 0)).norm() < 1e-14);
  const auto under_corner = near(1.2, 1.2, -0.1);  // behind the face's plane: the inner side
  CHECK(under_corner.distance == doctest::Approx(-0.3).epsilon(1e-14));
  CHECK((under_corner.normal + V(0.2, 0.2, -0.1) / 0.3).norm() < 1e-14);
  // Bilinear weights at the contact point.
  ct::Contact<S> c;
  c.xi = 0.25;
  c.eta = 0.5;
  const auto w = c.weights();
  CHECK(w[0] == doctest::Approx(0.375));
  CHECK(w[1] == doctest::Approx(0.125));
  CHECK(w[2] == doctest::Approx(0.125));
  CHECK(w[3] == doctest::Approx(0.375));
  CHECK(w[0] + w[1] + w[2] + w[3] == doctest::Approx(1.0).epsilon(1e-15));
}

TEST_CASE("3-D contact: the closest point of a warped face is never farther than any of 640 000 surface samples") {
  Positions x(3, 4);
  x << 0, 1.1, 0.9, -0.1,  //
      0, 0.1, 1.0, 0.9,    //
      0, 0.3, -0.1, 0.4;   // a twisted, non-planar face
  const auto g = one_face(x);
  constexpr int n = 800;
  std::vector<V> samples;
  samples.reserve((n + 1) * (n + 1));
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) samples.push_back(g.at(0, double(i) / n, double(j) / n));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.6, 1.6), w(-0.6, 0.9);
  int interior = 0, edges = 0;
  double worst_excess = -1, worst_on_surface = 0, worst_parallel = 0;
  for (int k = 0; k < 60; ++k) {
    const V p(u(rng), u(rng), w(rng));
    const auto f = g.signed_feature(0, p);
    double d_ref = 1e300;
    for (const V& s : samples) d_ref = std::min(d_ref, (p - s).norm());
    worst_excess = std::max(worst_excess, std::abs(f.distance) - d_ref);
    worst_on_surface = std::max(worst_on_surface, (g.at(0, f.xi, f.eta) - f.point).norm());
    // The normal is along x_p − x_C (interior: the face's normal there, a stationary point).
    worst_parallel = std::max(worst_parallel, (p - f.point - f.distance * f.normal).norm());
    (f.edge ? edges : interior) += 1;
  }
  MESSAGE("warped face: ", interior, " interior and ", edges, " edge or corner points; distance minus the sampled minimum ",
          worst_excess, " m at worst; the point off the surface by ", worst_on_surface, " m");
  CHECK(interior > 5);
  CHECK(edges > 5);
  CHECK(worst_excess <= 1e-12);       // never farther than a sample of the surface
  CHECK(worst_excess > -5e-3);        // and not nearer than the sampling allows (spacing ~1.4e-3 m)
  CHECK(worst_on_surface < 1e-14);
  CHECK(worst_parallel < 1e-9);
}

TEST_CASE("3-D contact: a block's boundary faces are its surface, oriented outward (area and the divergence theorem)") {
  const fem::Block<S> blk{.origin = V(0.1, -0.2, 0.05), .size = V(0.3, 0.2, 0.1), .nx = 3, .ny = 2, .nz = 4};
  const fem::Mesh<S> mesh = fem::make_block(blk);
  const auto faces = faces_of(mesh);
  CHECK(faces.size() == std::size_t(2 * (3 * 2 + 2 * 4 + 3 * 4)));
  ct::FaceGeometry<S> g;
  g.build(mesh.nodes(), faces);
  double area = 0, flux = 0;
  for (Index f = 0; f < g.size(); ++f) {
    const V c = g.at(f, 0.5, 0.5);
    const V n = g.normal(f, 0.5, 0.5);
    const double a = ((g.corner(f, 1) - g.corner(f, 0)).cross(g.corner(f, 3) - g.corner(f, 0))).norm();  // rectangles
    area += a;
    flux += c.dot(n) * a;  // ∮ x·n dA = 3 V
  }
  const double V0 = 0.3 * 0.2 * 0.1;
  CHECK(area == doctest::Approx(2 * (0.3 * 0.2 + 0.2 * 0.1 + 0.3 * 0.1)).epsilon(1e-12));
  CHECK(flux == doctest::Approx(3 * V0).epsilon(1e-12));
  // A 3-D mesh has faces and no segments.
  CHECK(mesh.boundary_segments().empty());
}

namespace {
// The sign of every point's nearest feature against an exact inside test: each
// point of a cloud around `mesh` gets a contact (huge margin and depth), and its
// distance d = gap + r_c must be < 0 exactly for the points inside.
template <class Inside>
void check_signs(const fem::Mesh<S>& mesh, Inside inside, const char* what) {
  const auto faces = faces_of(mesh);
  const ct::SearchParams<double> p{.contact_radius = 1e-12, .margin = 10, .max_depth = 10};
  const V lo = mesh.nodes().rowwise().minCoeff(), hi = mesh.nodes().rowwise().maxCoeff();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.3, 1.3);
  Positions x(3, 20000);
  for (Index i = 0; i < x.cols(); ++i)
    for (int k = 0; k < 3; ++k) x(k, i) = lo[k] + u(rng) * (hi[k] - lo[k]);
  const auto c = ct::find_face_contacts_brute_force<S>(mesh.nodes(), faces, p, x);
  REQUIRE(c.size() == std::size_t(x.cols()));
  int wrong = 0, n_inside = 0, edges = 0;
  for (const auto& k : c) {
    const double d = k.gap + p.contact_radius;
    const bool in = inside(V(x.col(k.particle)));
    n_inside += in;
    edges += k.edge;
    wrong += (d < 0) != in;
  }
  MESSAGE(std::string(what), ": ", n_inside, " of ", x.cols(), " points inside, ", edges, " nearest at an edge or corner, ", wrong,
          " with the wrong sign");
  CHECK(wrong == 0);
  CHECK(n_inside > 1000);
  CHECK(edges > 1000);
}
}  // namespace

TEST_CASE("3-D contact: the nearest feature's sign is the inside test, past acute edges and reflex ones") {
  // One hexahedron sheared into a parallelepiped whose edges meet at 35 and 145 degrees.
  Positions x(3, 8);
  const V a(1, 0, 0), b(std::cos(35 * M_PI / 180), std::sin(35 * M_PI / 180), 0), c(0.3, -0.2, 0.8);
  for (int n = 0; n < 8; ++n) {
    const auto& k = fem::detail::hex_corners[static_cast<std::size_t>(n)];
    x.col(n) = 0.5 * (k[0] + 1) * a + 0.5 * (k[1] + 1) * b + 0.5 * (k[2] + 1) * c;
  }
  const fem::Mesh<S> sheared(x, {{0, 1, 2, 3, 4, 5, 6, 7}});
  Eigen::Matrix3d A;
  A << a, b, c;
  const Eigen::Matrix3d Ai = A.inverse();
  check_signs(sheared, [&](const V& p) {
    const V w = Ai * p;
    return (w.array() > 0).all() && (w.array() < 1).all();
  }, "sheared hexahedron");
  // An L of three unit cubes: a reflex edge along z and reflex corners.
  Positions y(3, 24);
  std::vector<fem::Mesh<S>::Cell> cells;
  Index next = 0;
  std::vector<std::array<double, 3>> cubes{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  std::vector<V> points;
  auto node_at = [&](const V& p) {
    for (std::size_t q = 0; q < points.size(); ++q)
      if ((points[q] - p).norm() < 1e-12) return Index(q);
    points.push_back(p);
    return next++;
  };
  for (const auto& o : cubes) {
    fem::Mesh<S>::Cell cell{};
    for (int n = 0; n < 8; ++n) {
      const auto& k = fem::detail::hex_corners[static_cast<std::size_t>(n)];
      cell[static_cast<std::size_t>(n)] = node_at(V(o[0] + 0.5 * (k[0] + 1), o[1] + 0.5 * (k[1] + 1), o[2] + 0.5 * (k[2] + 1)));
    }
    cells.push_back(cell);
  }
  y.resize(3, static_cast<Index>(points.size()));
  for (std::size_t q = 0; q < points.size(); ++q) y.col(static_cast<Index>(q)) = points[q];
  const fem::Mesh<S> ell(y, cells);
  CHECK(ell.boundary_faces().size() == 14u);
  check_signs(ell, [&](const V& p) {
    const bool z = p.z() > 0 && p.z() < 1;
    return z && ((p.x() > 0 && p.x() < 2 && p.y() > 0 && p.y() < 1) || (p.x() > 0 && p.x() < 1 && p.y() > 0 && p.y() < 2));
  }, "L of three cubes");
}

TEST_CASE("3-D contact: the grid search finds exactly what the every-face search finds, on a deformed plate") {
  const fem::Block<S> blk{.size = V(0.4, 0.3, 0.02), .nx = 8, .ny = 6, .nz = 2};
  const fem::Mesh<S> mesh = fem::make_block(blk);
  Positions nodes = mesh.nodes();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-1e-3, 1e-3);
  for (Index q = 0; q < nodes.cols(); ++q)
    for (int k = 0; k < 3; ++k) nodes(k, q) += jitter(rng);
  for (Index q = 0; q < nodes.cols(); ++q) nodes(2, q) += 0.01 * std::sin(10 * nodes(0, q));  // bent
  const auto faces = faces_of(mesh);
  const ct::SearchParams<double> p{.contact_radius = 0.005, .margin = 0.0025, .max_depth = 0.01};
  std::uniform_real_distribution<double> ux(-0.02, 0.42), uy(-0.02, 0.32), uz(-0.03, 0.05);
  Positions x(3, 20000);
  for (Index i = 0; i < x.cols(); ++i) x.col(i) = V(ux(rng), uy(rng), uz(rng));
  ct::FaceSearch<S> search(p);
  search.build(nodes, faces);
  const auto grid = search.find(x);
  const auto all = ct::find_face_contacts_brute_force<S>(nodes, faces, p, x);
  REQUIRE(grid.size() == all.size());
  int inside = 0, edge = 0, mismatches = 0;
  for (std::size_t k = 0; k < grid.size(); ++k) {
    const auto &a = grid[k], &b = all[k];
    if (a.particle != b.particle || a.face != b.face || a.gap != b.gap || a.xi != b.xi || a.eta != b.eta) ++mismatches;
    inside += a.gap + p.contact_radius < 0;
    edge += a.edge;
  }
  MESSAGE(grid.size(), " contacts (", inside, " inside the plate, ", edge, " at an edge or corner)");
  CHECK(mismatches == 0);
  CHECK(inside > 100);
  CHECK(edge > 10);
  CHECK(grid.size() > 1000);
}

namespace {
using Fluid = sph::Fluid<S>;
using Plate = fem::Solver<S, fem::Hex8Eas<S>, fem::WilsonTheta, fem::RayleighModal>;
using Coupled = ct::CoupledSystem<Fluid, Plate>;
}  // namespace

TEST_CASE("3-D coupled: a water column at rest on a plate clamped on its four edges (action = reaction, none inside, "
          "Kirchhoff)") {
  // Water a × a × H on a square plate a × a × t clamped on its four side faces,
  // in a tank whose walls hold both. Kirchhoff: w = 0.00126 q a⁴ / D.
  const double g = 9.81, a = 0.1, H = 0.1, t = 0.004, dx = 0.01, E = 2e8, nu = 0.3, rho_s = 1000;
  const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(g, H), .gamma = 7};
  const sph::FluidParams<S> fp{.h = 1.33 * dx, .dx = dx, .gravity = V(0, 0, -g),
                               .tank = {.box = sphfem::Box<S>{V(0, 0, -3 * t), V(a, a, H + 0.05)}}};
  Fluid fluid(sph::water_block(sphfem::Box<S>{V(0, 0, 0), V(a, a, H)}, dx, eos, g), fp, eos);
  const fem::Block<S> blk{.origin = V(0, 0, -t), .size = V(a, a, t), .nx = 10, .ny = 10, .nz = 2};
  fem::Constraints<S> clamps;
  for (const fem::Face f : {fem::Face::x_lo, fem::Face::x_hi, fem::Face::y_lo, fem::Face::y_hi})
    clamps.clamp(blk.face_nodes(f));
  const fem::StVenantKirchhoff<S> mat{.E = E, .nu = nu, .rho = rho_s};
  Plate plate(fem::Structure<S, fem::Hex8Eas<S>>(fem::make_block(blk), mat, clamps, {.nonlinear = false}),
              fem::WilsonTheta{}, fem::RayleighModal{.zeta = 0.5});
  Coupled sys(fluid, plate, ct::ContactMechanics<S>{});
  double weight = 0;
  for (Index i = 0; i < fluid.particles().size(); ++i) weight += fluid.particles().m()[i] * g;

  // The same plate under the uniform pressure q = weight / a², statically.
  const double q = weight / (a * a);
  const fem::Structure<S, fem::Hex8Eas<S>> alone(fem::make_block(blk), mat, clamps, {.nonlinear = false});
  VectorX f = VectorX::Zero(alone.num_dofs());
  for (Index j = 0; j <= blk.ny; ++j)
    for (Index i = 0; i <= blk.nx; ++i) {
      const double wi = (i == 0 || i == blk.nx ? 0.5 : 1.0) / double(blk.nx), wj = (j == 0 || j == blk.ny ? 0.5 : 1.0) / double(blk.ny);
      f[3 * blk.node(i, j, blk.nz) + 2] = -q * a * a * wi * wj;
    }
  const VectorX u_static = alone.solve_static(f, 1);
  auto centre = [&](const VectorX& u) {
    double w = 0;
    for (Index k = 0; k <= blk.nz; ++k) w -= u[3 * blk.node(blk.nx / 2, blk.ny / 2, k) + 2] / double(blk.nz + 1);
    return w;
  };
  const double w_static = centre(u_static);
  const double D = E * t * t * t / (12 * (1 - nu * nu)), kirchhoff = 0.00126 * q * a * a * a * a / D;

  const double dt = 0.25 * fp.h / eos.c0, end_time = 0.15;
  double worst_balance = 0, deflection = 0, force = 0;
  Index inside = 0;
  int samples = 0, max_passes = 0;
  bool converged = true;
  while (fluid.time() < end_time) {
    const auto rec = sys.step(dt);
    worst_balance = std::max(worst_balance, (rec.force_on_fluid + rec.force_on_structure).norm() /
                                                std::max(rec.force_on_fluid.norm(), 1e-3));
    inside += rec.particles_inside;
    converged = converged && rec.converged;
    max_passes = std::max(max_passes, rec.passes);
    if (fluid.time() > 0.5 * end_time) {
      deflection += centre(plate.displacement());
      force += rec.force_on_fluid.z();
      ++samples;
    }
  }
  deflection /= samples;
  force /= samples;
  std::printf("3-D water column on a clamped plate: %td particles, %td hexahedra, %lld steps; contact force %.4f N "
              "(weight %.4f N, %+.2f %%); centre deflection %.4e m: %+.2f %% against the plate under uniform q "
              "(%.4e m), %+.2f %% against Kirchhoff (%.4e m); action-reaction %.2e; %td particle-steps inside; passes <= %d\n",
              fluid.particles().size(), plate.structure().mesh().num_elements(), static_cast<long long>(fluid.step_count()),
              force, weight, 100 * (force / weight - 1), deflection, 100 * (deflection / w_static - 1), w_static,
              100 * (deflection / kirchhoff - 1), kirchhoff, worst_balance, inside, max_passes);
  CHECK(worst_balance < 1e-12);
  CHECK(inside == 0);
  CHECK(converged);
  CHECK(force == doctest::Approx(weight).epsilon(0.02));
  CHECK(std::abs(deflection / w_static - 1) < 0.03);
  CHECK(std::abs(deflection / kirchhoff - 1) < 0.03);
}
