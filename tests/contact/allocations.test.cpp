// The parts of a coupled step that run every step keep their storage between
// steps: once warmed up on the largest problem, the segment search, the cache of
// compliance columns and the structure's blocked compliance solve allocate no
// heap memory at all. Counted with a replaced global operator new (this program
// only), so the test fails on any allocation that comes back.
#if defined(__GNUC__) && !defined(__clang__)
// The replaced operator delete frees what the replaced operator new took from
// malloc; g++ sees only the library's `new` inlined and warns of a mismatch.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include <sphfem/contact/contact_mechanics.hpp>
#include <sphfem/contact/contact_solve.hpp>
#include <sphfem/contact/segment_search.hpp>
#include <sphfem/fem.hpp>
#include <sphfem/scenes/paper.hpp>

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {
using S = sphfem::Space2d;
using sphfem::Index;
namespace ct = sphfem::contact;
namespace fem = sphfem::fem;
using Positions = Eigen::Matrix<double, 2, Eigen::Dynamic>;

// The paper's plate (4 × 30 Q4-EAS, clamped at the bottom), Wilson-θ.
using Solver = fem::Solver<S, fem::Q4Eas<S>, fem::WilsonTheta>;
fem::Structure<S, fem::Q4Eas<S>> paper_plate() {
  const sphfem::scenes::Plate spec = sphfem::scenes::paper_plate();
  const fem::Rectangle<S> r = sphfem::scenes::plate_rectangle<S>(spec);
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::bottom));
  return {fem::make_rectangle(r), sphfem::scenes::plate_material<S>(spec), c, {.nonlinear = true}};
}

// Particles in a band around the plate's faces: `per_face` along each long face.
Positions particles_near(const Solver& s, Index per_face, double offset) {
  double x_lo = 1e9, x_hi = -1e9, y_hi = -1e9;
  for (Index n = 0; n < s.num_nodes(); ++n) {
    const auto p = s.node_position(n);
    x_lo = std::min(x_lo, p.x()), x_hi = std::max(x_hi, p.x()), y_hi = std::max(y_hi, p.y());
  }
  Positions x(2, 2 * per_face);
  for (Index k = 0; k < per_face; ++k) {
    const double y = y_hi * (k + 0.5) / double(per_face);
    x.col(2 * k) = Eigen::Vector2d(x_lo - offset, y);
    x.col(2 * k + 1) = Eigen::Vector2d(x_hi + offset, y);
  }
  return x;
}
}  // namespace

TEST_CASE("The counter sees an allocation (so that a count of zero means something)") {
  const long before = g_allocations.load();
  auto* v = new std::vector<double>(100);
  const long made = g_allocations.load() - before;
  delete v;
  CHECK(made == 2);
}

TEST_CASE("Rebuilding the segment search and finding contacts allocate nothing once warmed up") {
  const Solver s(paper_plate(), fem::WilsonTheta{});
  Positions nodes(2, s.num_nodes());
  for (Index n = 0; n < s.num_nodes(); ++n) nodes.col(n) = s.node_position(n);
  std::vector<ct::Segment> segments;
  for (const auto& e : s.boundary_segments()) segments.push_back({e.a, e.b});
  const double dx = 2e-3;
  ct::SegmentSearch<S> search({.contact_radius = 0.5 * dx, .margin = 0.5 * dx, .max_depth = dx});
  std::vector<ct::Contact<S>> found;
  const Positions many = particles_near(s, 40, 0.6 * dx), few = particles_near(s, 5, 0.6 * dx);
  search.build(nodes, segments);
  search.find_into(many, found);  // the largest set first: the storage grows to it
  REQUIRE(found.size() == 80);
  const long before = g_allocations.load();
  for (int step = 0; step < 20; ++step) {
    nodes.row(0).array() += 1e-6;  // the plate moves a little each step
    search.build(nodes, segments);
    search.find_into(step % 2 ? many : few, found);
  }
  const long made = g_allocations.load() - before;
  MESSAGE("allocations in 20 rebuilds and searches: ", made);
  CHECK(made == 0);
  CHECK(found.size() == 80);
}

TEST_CASE("The compliance cache and the structure's blocked solve allocate nothing once warmed up") {
  Solver s(paper_plate(), fem::WilsonTheta{});
  s.begin_step(2e-5);
  using Compliance = ct::StructureCompliance<Solver, Eigen::VectorXd>;
  ct::ComplianceColumns<double, Compliance> cols(Compliance{&s}, s.num_dofs());
  // The dofs of 40 boundary nodes, and a subset of them.
  std::vector<Index> all, some;
  for (std::size_t k = 0; k < 40; ++k) {
    const Index n = s.boundary_segments()[k].a;
    all.push_back(2 * n), all.push_back(2 * n + 1);
    if (k % 4 == 0) some.push_back(2 * n);
  }
  cols.prefetch(all);  // the largest block first
  const Eigen::VectorXd reference = cols.column(all[7]);
  const long before = g_allocations.load();
  double checksum = 0;
  for (int step = 0; step < 10; ++step) {
    cols.reset(Compliance{&s});
    cols.prefetch(step % 2 ? all : some);
    checksum += cols.column(some.back()).squaredNorm();
  }
  const long made = g_allocations.load() - before;
  MESSAGE("allocations in 10 cleared-and-refilled caches: ", made, " (checksum ", checksum, ")");
  CHECK(made == 0);
  // The reused storage gives the same column as the first fill, bit for bit.
  cols.reset(Compliance{&s});
  cols.prefetch(all);
  CHECK(Eigen::VectorXd(cols.column(all[7])) == reference);
}

TEST_CASE("reserve keeps the bytes reservation_bytes states, for the paper's plate") {
  const Solver s(paper_plate(), fem::WilsonTheta{});
  // Boundary nodes counted from the segments, independently of reserve().
  std::vector<char> on(static_cast<std::size_t>(s.num_nodes()), 0);
  for (const auto& e : s.boundary_segments()) on[static_cast<std::size_t>(e.a)] = on[static_cast<std::size_t>(e.b)] = 1;
  const auto b = static_cast<std::size_t>(2 * std::count(on.begin(), on.end(), char(1)));
  const auto n = static_cast<std::size_t>(s.num_dofs());
  const auto f = n - 2 * 5;  // the 5 bottom nodes of the 4 × 30 plate are clamped
  CHECK(b == 4 * (4 + 30));
  ct::ContactMechanics<S> cm;
  const std::size_t kept = cm.reserve(s);
  CHECK(kept == ct::reservation_bytes<std::size_t>(n, f, b, sizeof(double)));
  // The estimate in floating point (for a memory budget) is the same number.
  CHECK(ct::reservation_bytes<double>(double(n), double(f), double(b), 8.0) == double(kept));
  MESSAGE("reserved ", kept, " bytes for n = ", n, ", f = ", f, ", b = ", b);
}
