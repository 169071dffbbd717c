#pragma once
/// \file
/// The grid search of particles against a structure's boundary facets, for any
/// dimension: a uniform grid of the facets (each binned by its bounding box
/// inflated by the search radius) is rebuilt whenever the structure moves; each
/// particle looks into its own cell only, so the cost is O(particles + facets),
/// never all-pairs. What a facet is, and which of its features a point is
/// nearest, is the `Geometry` policy's: `SegmentGeometry` (2-D,
/// segment_search.hpp) and `FaceGeometry` (3-D, face_search.hpp).

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include <sphfem/contact/contact_point.hpp>
#include <sphfem/core/error.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::contact {

/// Grid search of particles against the facets of `Geometry` (`Facet`,
/// `Feature`, `build`, `size`, `bounds`, `extent`, `feature`, `keep_nearest`,
/// `to_contact`). Build once per structure configuration, then
/// query any number of particle sets.
template <SpaceLike S, class Geometry>
class FacetSearch {
 public:
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  using Positions = typename Geometry::Positions;
  using Facet = typename Geometry::Facet;

  /// Validates `params` (throws `std::invalid_argument`).
  explicit FacetSearch(SearchParams<Scalar> params) : params_(params) { params_.validate(); }

  /// The parameters in use.
  [[nodiscard]] const SearchParams<Scalar>& params() const { return params_; }
  /// The facet geometry of the last build.
  [[nodiscard]] const Geometry& geometry() const { return geometry_; }

  /// Rebuilds the grid for the current node positions (D × n_nodes, m).
  /// Cell size max(search radius, mean facet extent).
  void build(const Eigen::Ref<const Positions>& nodes, std::span<const Facet> facets) {
    geometry_.build(nodes, facets);
    const Index m = geometry_.size();
    cell_start_.assign(1, 0);
    cell_facets_.clear();
    n_cells_ = IVec::Zero();
    if (m == 0) return;
    // Inflate a hair more than the radius so that round-off at a bin edge cannot hide a feature.
    const Scalar inflate = params_.radius() * Scalar(1 + 1e-9) + std::numeric_limits<Scalar>::epsilon();
    inflate_ = inflate;
    Vector lo = Vector::Constant(std::numeric_limits<Scalar>::max());
    Vector hi = -lo;
    Scalar total_extent = 0;
    box_lo_.resize(S::dim, m);
    box_hi_.resize(S::dim, m);
    for (Index s = 0; s < m; ++s) {
      const auto [a, b] = geometry_.bounds(s);
      box_lo_.col(s) = a;
      box_hi_.col(s) = b;
      lo = lo.cwiseMin(a);
      hi = hi.cwiseMax(b);
      total_extent += geometry_.extent(s);
    }
    lo.array() -= inflate;
    hi.array() += inflate;
    cell_ = std::max(params_.radius(), total_extent / Scalar(m));
    origin_ = lo;
    for (int k = 0; k < S::dim; ++k) n_cells_[k] = static_cast<Index>(std::floor((hi[k] - lo[k]) / cell_)) + 1;
    const Index n_total = n_cells_.prod();
    std::vector<Index>& count = count_;  // scratch kept with its capacity: a build every step
    count.assign(static_cast<std::size_t>(n_total) + 1, 0);
    auto for_cells = [&](Index s, auto&& fn) {
      const auto [a, b] = geometry_.bounds(s);
      const IVec c0 = cell_of((a.array() - inflate).matrix());
      const IVec c1 = cell_of((b.array() + inflate).matrix());
      if constexpr (S::dim == 2) {
        for (Index j = c0[1]; j <= c1[1]; ++j)
          for (Index i = c0[0]; i <= c1[0]; ++i) fn(i + n_cells_[0] * j);
      } else {
        for (Index k = c0[2]; k <= c1[2]; ++k)
          for (Index j = c0[1]; j <= c1[1]; ++j)
            for (Index i = c0[0]; i <= c1[0]; ++i) fn(i + n_cells_[0] * (j + n_cells_[1] * k));
      }
    };
    for (Index s = 0; s < m; ++s) for_cells(s, [&](Index c) { ++count[static_cast<std::size_t>(c) + 1]; });
    for (Index c = 0; c < n_total; ++c) count[static_cast<std::size_t>(c) + 1] += count[static_cast<std::size_t>(c)];
    cell_start_.assign(count.begin(), count.end());
    cell_facets_.resize(static_cast<std::size_t>(count.back()));
    std::vector<Index>& fill = fill_;
    fill.assign(count.begin(), count.end() - 1);
    for (Index s = 0; s < m; ++s)  // ascending s: each cell lists its facets in order
      for_cells(s, [&](Index c) { cell_facets_[static_cast<std::size_t>(fill[static_cast<std::size_t>(c)]++)] = s; });
  }

  /// The contact of one particle at `x` (index `particle`), or none.
  [[nodiscard]] std::optional<Contact<S>> query(const Vector& x, Index particle) const {
    if (cell_start_.size() < 2) return std::nullopt;
    const Vector q = (x - origin_) / cell_;
    for (int k = 0; k < S::dim; ++k)
      if (!(q[k] >= Scalar(0) && q[k] < Scalar(n_cells_[k]))) return std::nullopt;
    const IVec c = cell_of(x);
    Index cell = c[S::dim - 1];
    for (int k = S::dim - 2; k >= 0; --k) cell = c[k] + n_cells_[k] * cell;
    // A facet whose bounding box lies farther than the nearest feature found so far
    // (or than the search radius) cannot be nearer, nor give a contact: it is
    // skipped before its feature, the costly part, is evaluated. The bound is
    // widened by 1e-9 relative, far above the round-off of either distance, so a
    // facet that could tie or win is always evaluated: the result is the same as
    // evaluating every facet of the cell.
    typename Geometry::Feature best;
    Scalar bound2 = inflate_ * inflate_;
    const Scalar tiny = std::numeric_limits<Scalar>::epsilon() * cell_;
    for (Index k = cell_start_[static_cast<std::size_t>(cell)]; k < cell_start_[static_cast<std::size_t>(cell) + 1]; ++k) {
      const Index s = cell_facets_[static_cast<std::size_t>(k)];
      Scalar d2 = 0;
      for (int a = 0; a < S::dim; ++a) {
        const Scalar t = std::max({box_lo_(a, s) - x[a], x[a] - box_hi_(a, s), Scalar(0)});
        d2 += t * t;
      }
      if (d2 > bound2) continue;
      Geometry::keep_nearest(best, geometry_.feature(s, x));
      if (best.found()) {
        const Scalar b = std::abs(best.distance) * Scalar(1 + 1e-9) + tiny;
        bound2 = std::min(bound2, b * b);
      }
    }
    return geometry_.to_contact(best, particle, params_, x);
  }

  /// Contacts of all particles (D × n positions, m): at most one per particle,
  /// in ascending particle order. Deterministic for any thread count. Reuses
  /// scratch buffers, so one object must not run `find` from two threads at once.
  [[nodiscard]] std::vector<Contact<S>> find(const Eigen::Ref<const Positions>& x) const {
    std::vector<Contact<S>> out;
    find_into(x, out);
    return out;
  }
  /// `find(x)` written into `out` (its contents replaced, its capacity kept).
  void find_into(const Eigen::Ref<const Positions>& x, std::vector<Contact<S>>& out) const {
    const Index n = x.cols();
    // Each thread keeps the hits of its contiguous, ascending share of the
    // particles; the shares are joined in order. (A shared hit flag per particle,
    // scanned afterwards, moved every flag's cache line between the cores.)
    const int parts = n >= 2048 ? num_threads() : 1;
    parts_.resize(static_cast<std::size_t>(parts));
    for (auto& p : parts_) p.clear();  // a smaller team than asked leaves some empty
    SPHFEM_PRAGMA(omp parallel num_threads(parts) if (parts > 1))
    {
      const int t = thread_index(), nt = team_size();
      auto& mine = parts_[static_cast<std::size_t>(t)];
      const Index lo = n * t / nt, hi = n * (t + 1) / nt;
      for (Index i = lo; i < hi; ++i)
        if (auto c = query(x.col(i), i)) mine.push_back(*c);
    }
    std::size_t total = 0;
    for (int t = 0; t < parts; ++t) total += parts_[static_cast<std::size_t>(t)].size();
    out.clear();
    out.reserve(total);
    for (int t = 0; t < parts; ++t)
      out.insert(out.end(), parts_[static_cast<std::size_t>(t)].begin(), parts_[static_cast<std::size_t>(t)].end());
  }

 private:
  using IVec = typename S::IVector;
  [[nodiscard]] IVec cell_of(const Vector& x) const {
    IVec c;
    for (int k = 0; k < S::dim; ++k)
      c[k] = std::clamp<Index>(static_cast<Index>(std::floor((x[k] - origin_[k]) / cell_)), 0, n_cells_[k] - 1);
    return c;
  }

  SearchParams<Scalar> params_;
  Geometry geometry_;
  Vector origin_ = Vector::Zero();
  Scalar cell_ = 1;
  Scalar inflate_ = 0;       // the search radius a facet's cells are inflated by, m
  Positions box_lo_, box_hi_;  // each facet's bounding box (D × facets), m
  IVec n_cells_ = IVec::Zero();
  std::vector<Index> cell_start_{0};
  std::vector<Index> cell_facets_;
  std::vector<Index> count_, fill_;                      // build's scratch
  mutable std::vector<std::vector<Contact<S>>> parts_;  // per-thread hits of `find`
};

/// Reference for tests: every particle against every facet, the same feature rule.
template <SpaceLike S, class Geometry>
[[nodiscard]] std::vector<Contact<S>> find_facet_contacts_brute_force(
    const Eigen::Ref<const typename Geometry::Positions>& nodes, std::span<const typename Geometry::Facet> facets,
    const SearchParams<typename S::Scalar>& params, const Eigen::Ref<const typename Geometry::Positions>& x) {
  params.validate();
  Geometry geo;
  geo.build(nodes, facets);
  std::vector<Contact<S>> out;
  for (Index i = 0; i < x.cols(); ++i) {
    typename Geometry::Feature best;
    for (Index s = 0; s < geo.size(); ++s) Geometry::keep_nearest(best, geo.feature(s, x.col(i)));
    if (auto c = geo.to_contact(best, i, params, x.col(i))) out.push_back(*c);
  }
  return out;
}

}  // namespace sphfem::contact
