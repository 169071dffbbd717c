#include <doctest/doctest.h>

#include <algorithm>
#include <random>
#include <vector>

#include <sphfem/sph/cell_list.hpp>
#include <sphfem/sph/particles.hpp>

using namespace sphfem;
using namespace sphfem::sph;

namespace {

/// Points on a lattice whose spacing divides the cell size (so many lie exactly on
/// cell faces), the domain's corners, and random points, some outside the domain.
template <class S>
Eigen::Matrix<typename S::Scalar, S::dim, Eigen::Dynamic> scene(const Box<S>& box, double cell) {
  using V = typename S::Vector;
  std::vector<V> pts;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.2, 1.2);
  const double step = cell / 2;
  typename S::IVector n;
  for (int k = 0; k < S::dim; ++k) n[k] = static_cast<Index>((box.hi[k] - box.lo[k]) / step) + 1;
  Index total = n.prod();
  for (Index q = 0; q < total; ++q) {
    Index r = q;
    V x;
    for (int k = 0; k < S::dim; ++k) x[k] = box.lo[k] + static_cast<double>(r % n[k]) * step, r /= n[k];
    pts.push_back(x);
  }
  for (int c = 0; c < (1 << S::dim); ++c) {  // every corner of the domain
    V x;
    for (int k = 0; k < S::dim; ++k) x[k] = (c >> k) & 1 ? box.hi[k] : box.lo[k];
    pts.push_back(x);
  }
  for (int i = 0; i < 400; ++i) {
    V x;
    for (int k = 0; k < S::dim; ++k) x[k] = box.lo[k] + u(rng) * (box.hi[k] - box.lo[k]);
    pts.push_back(x);
  }
  Eigen::Matrix<typename S::Scalar, S::dim, Eigen::Dynamic> m(S::dim, static_cast<Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) m.col(static_cast<Index>(i)) = pts[i];
  return m;
}

}  // namespace

TEST_CASE_TEMPLATE("The cell list finds exactly the brute-force neighbours", S, Space2d, Space3d) {
  using V = typename S::Vector;
  Box<S> box{V::Zero(), V::Constant(1.0)};
  box.hi[0] = 1.3;
  const double cell = S::dim == 2 ? 0.1 : 0.25;
  const auto x = scene(box, cell);
  CellList<S> cl(box, cell);
  cl.build(x);
  const Index n = x.cols();
  // Binning is a permutation, cell by cell.
  std::vector<Index> seen(cl.order().begin(), cl.order().end());
  std::sort(seen.begin(), seen.end());
  for (Index i = 0; i < n; ++i) REQUIRE(seen[static_cast<std::size_t>(i)] == i);
  CHECK(cl.cell_start().back() == n);
  long long pairs = 0, mismatches = 0;
  for (Index i = 0; i < n; ++i) {
    std::vector<Index> fast, brute;
    cl.for_each_candidate(V(x.col(i)), [&](Index j) {
      if ((x.col(i) - x.col(j)).norm() <= cell) fast.push_back(j);
    });
    for (Index j = 0; j < n; ++j)
      if ((x.col(i) - x.col(j)).norm() <= cell) brute.push_back(j);
    std::sort(fast.begin(), fast.end());
    pairs += static_cast<long long>(brute.size());
    if (fast != brute) ++mismatches;
  }
  CHECK(mismatches == 0);
  CHECK(pairs > 10 * n);  // the scene really has neighbours at the cell distance
}

TEST_CASE("The cell list puts points on faces and corners into a definite cell") {
  using S = Space2d;
  const Box<S> box{S::Vector(0, 0), S::Vector(1, 1)};
  CellList<S> cl(box, 0.25);
  CHECK(cl.cells() == S::IVector(4, 4));
  CHECK(cl.cell_coords(S::Vector(0.25, 0.5)) == S::IVector(1, 2));  // a face belongs to the upper cell
  CHECK(cl.cell_coords(S::Vector(1, 1)) == S::IVector(3, 3));       // the upper corner is clamped in
  CHECK(cl.cell_coords(S::Vector(-5, 7)) == S::IVector(0, 3));      // outside: clamped
  CHECK(cl.cell_coords(S::Vector(std::nan(""), 0.1)) == S::IVector(0, 0));
}

TEST_CASE("The cell list's sliced counting sort is the stable sort by cell, on any number of threads") {
  using S = Space2d;
  using V = S::Vector;
  const Box<S> box{V(0, 0), V(2, 1)};
  CellList<S> cl(box, 0.02);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.1, 1.1);
  const Index n = 20000;  // several slices of points
  const int threads_before = num_threads();
  Eigen::Matrix<double, 2, Eigen::Dynamic> x(2, n);
  for (Index i = 0; i < n; ++i) x.col(i) = V(2 * u(rng), u(rng));
  for (const bool nearly_sorted : {false, true}) {
    if (nearly_sorted) {
      // In cell order, then a few points moved a little, as between two steps.
      cl.build(x);
      Eigen::Matrix<double, 2, Eigen::Dynamic> y(2, n);
      for (Index k = 0; k < n; ++k) y.col(k) = x.col(cl.order()[static_cast<std::size_t>(k)]);
      for (Index k = 0; k < n; k += 97) y(0, k) += 0.03;
      x = y;
    }
    std::vector<Index> expected(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) expected[static_cast<std::size_t>(i)] = i;
    std::stable_sort(expected.begin(), expected.end(),
                     [&](Index a, Index b) { return cl.cell_index(V(x.col(a))) < cl.cell_index(V(x.col(b))); });
    for (const int threads : {1, 2, 3}) {
      set_num_threads(threads);
      cl.build(x);
      const std::vector<Index> got(cl.order().begin(), cl.order().end());
      CHECK_MESSAGE(got == expected, "threads ", threads, ", nearly sorted ", nearly_sorted);
      Index mismatched_starts = 0;
      for (Index c = 0; c < cl.cell_count(); ++c) {
        const Index b = cl.cell_start()[static_cast<std::size_t>(c)], e = cl.cell_start()[static_cast<std::size_t>(c) + 1];
        for (Index s = b; s < e; ++s) mismatched_starts += cl.cell_index(V(x.col(cl.order()[static_cast<std::size_t>(s)]))) != c;
      }
      CHECK(mismatched_starts == 0);
      CHECK(cl.cell_start().back() == n);
    }
  }
  set_num_threads(threads_before);
}

TEST_CASE("Particles reorder every field together and keep their ids") {
  Particles<Space2d> p(3);
  for (Index i = 0; i < 3; ++i) {
    p.x().col(i) = Space2d::Vector(i, 10 + i);
    p.v().col(i) = Space2d::Vector(20 + i, 0);
    p.a().col(i).setConstant(30 + i);
    p.a_ext().col(i).setConstant(40 + i);
    p.rho()[i] = 50 + i;
    p.drho()[i] = 60 + i;
    p.p()[i] = 70 + i;
    p.m()[i] = 80 + i;
  }
  const std::vector<Index> order{2, 0, 1};
  p.reorder(order);
  for (Index k = 0; k < 3; ++k) {
    const Index i = order[static_cast<std::size_t>(k)];
    CHECK(p.id()[k] == i);
    CHECK(p.x()(1, k) == 10 + i);
    CHECK(p.v()(0, k) == 20 + i);
    CHECK(p.a()(1, k) == 30 + i);
    CHECK(p.a_ext()(0, k) == 40 + i);
    CHECK(p.rho()[k] == 50 + i);
    CHECK(p.drho()[k] == 60 + i);
    CHECK(p.p()[k] == 70 + i);
    CHECK(p.m()[k] == 80 + i);
  }
  CHECK_THROWS_AS(CellList<Space2d>(Box<Space2d>{}, 0.1), std::invalid_argument);
  CHECK_THROWS_AS(CellList<Space2d>(Box<Space2d>{Space2d::Vector(0, 0), Space2d::Vector(1, 1)}, -1.0), std::invalid_argument);
}
