#pragma once
/// \file
/// Contact search (paper §3, METHOD.md §3): fluid particles are the contactors,
/// the structure's boundary edges the target segments. A uniform grid of the
/// segments (each binned by its bounding box inflated by the search radius) is
/// rebuilt whenever the structure moves; each particle looks into its own cell
/// only, so the cost is O(particles + segments), never all-pairs.
///
/// Feature rule (documented in docs/coupling.md): per particle, the candidate
/// features are the segment interiors with ξ ∈ [0, 1] and the vertex wedges
/// (the region past the end of the incoming segment and before the start of the
/// outgoing one, where the closest boundary point is the vertex itself). The
/// nearest feature (smallest unsigned distance) wins, so a particle outside one
/// face of a thin plate never sees the opposite face, and a particle that went
/// in is pushed out of the face it is closest to. A vertex contact has
/// ξ = 0 on the outgoing segment (all force to the vertex node) and the radial
/// normal (x_p − x_V)/|x_p − x_V|.

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include <sphfem/core/error.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::contact {

/// A target segment: structure node `a` to node `b`. The boundary runs
/// counter-clockwise, so the outward unit normal of a→b is (t_y, −t_x).
struct Segment {
  Index a = 0;  ///< first node
  Index b = 0;  ///< second node
};

/// One candidate contact between a particle and a segment (or its start vertex).
template <SpaceLike S>
struct Contact {
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  Index particle = 0;          ///< particle index
  Index segment = 0;           ///< segment index
  Index node_a = 0;            ///< node A of the segment (gets (1 − ξ) of the reaction)
  Index node_b = 0;            ///< node B of the segment (gets ξ of the reaction)
  Scalar xi = 0;               ///< ξ = (x_p − x_A)·t / l ∈ [0, 1]; 0 for a vertex contact
  Vector normal = Vector::Zero();  ///< outward unit normal at the contact point
  Vector point = Vector::Zero();   ///< closest point x_C = (1 − ξ) x_A + ξ x_B, m
  Scalar gap = 0;              ///< g = n·(x_p − x_C) − r_c, m; < 0 means penetration
  bool vertex = false;         ///< true when the closest boundary point is the vertex A

  /// In contact now (the solve starts from these): g < 0.
  [[nodiscard]] bool active() const { return gap < Scalar(0); }
};

/// Contact search parameters (lengths in m).
template <class Scalar>
struct SearchParams {
  Scalar contact_radius = 0;  ///< r_c > 0 (METHOD.md: dx/2)
  Scalar margin = 0;          ///< also report particles with 0 ≤ g < margin (≥ 0), for the active set
  Scalar max_depth = 0;       ///< ignore particles deeper than this behind a face (> 0; e.g. half the plate thickness)

  /// Throws `std::invalid_argument` unless r_c > 0, margin ≥ 0, max_depth > 0.
  void validate() const {
    require_positive(contact_radius, "contact::SearchParams", "contact_radius");
    require_non_negative(margin, "contact::SearchParams", "margin");
    require_positive(max_depth, "contact::SearchParams", "max_depth");
  }
  /// Distance within which a feature can matter: max(r_c + margin, max_depth), m.
  [[nodiscard]] Scalar radius() const { return std::max(contact_radius + margin, max_depth); }
};

/// Per-segment geometry at the current node positions, shared by the grid search
/// and the brute-force reference so that both classify a point identically.
template <SpaceLike S>
class SegmentGeometry {
 public:
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  using Positions = Eigen::Matrix<Scalar, S::dim, Eigen::Dynamic>;
  static_assert(S::dim == 2, "sphfem::contact: segments are 2-D boundary edges");

  /// One nearest-feature evaluation: signed distance d (> 0 outside), ξ, normal.
  struct Feature {
    Index segment = -1;
    Scalar distance = std::numeric_limits<Scalar>::infinity();  ///< signed distance to the boundary, m
    Scalar xi = 0;
    Vector normal = Vector::Zero();
    bool vertex = false;
    [[nodiscard]] bool found() const { return segment >= 0; }
  };

  /// Recomputes tangents, lengths, normals and vertex adjacency. `nodes` is D × n_nodes (m).
  /// Throws `std::invalid_argument` for a node index out of range or a zero-length segment.
  void build(const Eigen::Ref<const Positions>& nodes, std::span<const Segment> segments) {
    const auto m = static_cast<Index>(segments.size());
    segments_.assign(segments.begin(), segments.end());
    xa_.resize(S::dim, m);
    t_.resize(S::dim, m);
    len_.resize(m);
    prev_.assign(static_cast<std::size_t>(m), -1);
    std::vector<Index>& incoming = incoming_;
    incoming.assign(static_cast<std::size_t>(nodes.cols()), -1);
    for (Index s = 0; s < m; ++s) {
      const Segment& e = segments_[static_cast<std::size_t>(s)];
      if (!(e.a >= 0 && e.a < nodes.cols() && e.b >= 0 && e.b < nodes.cols()))
        invalid("contact::SegmentGeometry", "segment nodes", detail::cat("lie in [0, ", nodes.cols(), ")"),
                detail::cat("segment ", s, ": ", e.a, ", ", e.b));
      const Vector d = nodes.col(e.b) - nodes.col(e.a);
      const Scalar l = d.norm();
      if (!(l > Scalar(0) && std::isfinite(l)))
        invalid("contact::SegmentGeometry", "segment length", "be finite and > 0", detail::cat("segment ", s, ": ", l));
      xa_.col(s) = nodes.col(e.a);
      t_.col(s) = d / l;
      len_[s] = l;
      incoming[static_cast<std::size_t>(e.b)] = s;
    }
    for (Index s = 0; s < m; ++s) prev_[static_cast<std::size_t>(s)] = incoming[static_cast<std::size_t>(segments_[static_cast<std::size_t>(s)].a)];
  }

  /// Number of segments.
  [[nodiscard]] Index size() const { return len_.size(); }
  /// Segment `s`.
  [[nodiscard]] const Segment& segment(Index s) const { return segments_[static_cast<std::size_t>(s)]; }
  /// Start point x_A of segment `s`, m.
  [[nodiscard]] Vector start(Index s) const { return xa_.col(s); }
  /// End point x_B of segment `s`, m.
  [[nodiscard]] Vector end(Index s) const { return xa_.col(s) + len_[s] * t_.col(s); }
  /// Outward unit normal of segment `s`: (t_y, −t_x).
  [[nodiscard]] Vector normal(Index s) const { return Vector(t_(1, s), -t_(0, s)); }

  /// The feature of segment `s` that `x` projects onto, if any: the interior
  /// (ξ ∈ [0, 1]) or the wedge of its start vertex (ξ < 0 here and ξ > 1 on the
  /// incoming segment). At most one per segment, so (|d|, s) orders features uniquely.
  [[nodiscard]] Feature feature(Index s, const Vector& x) const {
    Feature f;
    const Vector r = x - xa_.col(s);
    const Scalar xi = r.dot(t_.col(s)) / len_[s];
    if (xi >= Scalar(0) && xi <= Scalar(1)) {
      f.segment = s;
      f.xi = xi;
      f.normal = normal(s);
      f.distance = f.normal.dot(r - xi * len_[s] * t_.col(s));
      return f;
    }
    const Index p = prev_[static_cast<std::size_t>(s)];
    if (xi < Scalar(0) && p >= 0) {
      const Scalar xi_p = (x - xa_.col(p)).dot(t_.col(p)) / len_[p];
      const Scalar rn = r.norm();
      if (xi_p > Scalar(1) && rn > Scalar(0)) {
        // Convex vertex (left turn of a counter-clockwise boundary): the wedge is outside.
        const Scalar turn = t_(0, p) * t_(1, s) - t_(1, p) * t_(0, s);
        const Scalar sign = turn >= Scalar(0) ? Scalar(1) : Scalar(-1);
        f.segment = s;
        f.xi = 0;
        f.vertex = true;
        f.normal = sign * r / rn;
        f.distance = sign * rn;
      }
    }
    return f;
  }

  /// Keeps the nearer of two features (ties: the lower segment index).
  static void keep_nearest(Feature& best, const Feature& f) {
    if (!f.found()) return;
    const Scalar df = std::abs(f.distance), db = std::abs(best.distance);
    if (!best.found() || df < db || (df == db && f.segment < best.segment)) best = f;
  }

  /// Turns the nearest feature into a contact when it qualifies:
  /// g = d − r_c < margin and d ≥ −max_depth.
  [[nodiscard]] std::optional<Contact<S>> to_contact(const Feature& f, Index particle,
                                                     const SearchParams<Scalar>& p) const {
    if (!f.found()) return std::nullopt;
    const Scalar g = f.distance - p.contact_radius;
    if (!(g < p.margin) || f.distance < -p.max_depth) return std::nullopt;
    Contact<S> c;
    c.particle = particle;
    c.segment = f.segment;
    c.node_a = segment(f.segment).a;
    c.node_b = segment(f.segment).b;
    c.xi = f.xi;
    c.normal = f.normal;
    c.point = xa_.col(f.segment) + f.xi * len_[f.segment] * t_.col(f.segment);
    c.gap = g;
    c.vertex = f.vertex;
    return c;
  }

 private:
  std::vector<Segment> segments_;
  Positions xa_, t_;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> len_;
  std::vector<Index> prev_;      // incoming segment at node a, or -1
  std::vector<Index> incoming_;  // build's scratch: per node, the segment ending there
};

/// Grid search of particles against segments. Build once per structure
/// configuration, then query any number of particle sets.
template <SpaceLike S>
class SegmentSearch {
 public:
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  using Positions = typename SegmentGeometry<S>::Positions;

  /// Validates `params` (throws `std::invalid_argument`).
  explicit SegmentSearch(SearchParams<Scalar> params) : params_(params) { params_.validate(); }

  /// The parameters in use.
  [[nodiscard]] const SearchParams<Scalar>& params() const { return params_; }
  /// The segment geometry of the last build.
  [[nodiscard]] const SegmentGeometry<S>& geometry() const { return geometry_; }

  /// Rebuilds the grid for the current node positions (D × n_nodes, m).
  /// Cell size max(search radius, mean segment length).
  void build(const Eigen::Ref<const Positions>& nodes, std::span<const Segment> segments) {
    geometry_.build(nodes, segments);
    const Index m = geometry_.size();
    cell_start_.assign(1, 0);
    cell_segments_.clear();
    n_cells_ = IVec::Zero();
    if (m == 0) return;
    // Inflate a hair more than the radius so that round-off at a bin edge cannot hide a feature.
    const Scalar inflate = params_.radius() * Scalar(1 + 1e-9) + std::numeric_limits<Scalar>::epsilon();
    Vector lo = Vector::Constant(std::numeric_limits<Scalar>::max());
    Vector hi = -lo;
    Scalar total_len = 0;
    for (Index s = 0; s < m; ++s) {
      const Vector a = geometry_.start(s), b = geometry_.end(s);
      lo = lo.cwiseMin(a.cwiseMin(b));
      hi = hi.cwiseMax(a.cwiseMax(b));
      total_len += (b - a).norm();
    }
    lo.array() -= inflate;
    hi.array() += inflate;
    cell_ = std::max(params_.radius(), total_len / Scalar(m));
    origin_ = lo;
    for (int k = 0; k < S::dim; ++k) n_cells_[k] = static_cast<Index>(std::floor((hi[k] - lo[k]) / cell_)) + 1;
    const Index n_total = n_cells_.prod();
    std::vector<Index>& count = count_;  // scratch kept with its capacity: a build every step
    count.assign(static_cast<std::size_t>(n_total) + 1, 0);
    auto for_cells = [&](Index s, auto&& fn) {
      const Vector a = geometry_.start(s), b = geometry_.end(s);
      const IVec c0 = cell_of((a.cwiseMin(b).array() - inflate).matrix());
      const IVec c1 = cell_of((a.cwiseMax(b).array() + inflate).matrix());
      for (Index j = c0[1]; j <= c1[1]; ++j)
        for (Index i = c0[0]; i <= c1[0]; ++i) fn(i + n_cells_[0] * j);
    };
    for (Index s = 0; s < m; ++s) for_cells(s, [&](Index c) { ++count[static_cast<std::size_t>(c) + 1]; });
    for (Index c = 0; c < n_total; ++c) count[static_cast<std::size_t>(c) + 1] += count[static_cast<std::size_t>(c)];
    cell_start_.assign(count.begin(), count.end());
    cell_segments_.resize(static_cast<std::size_t>(count.back()));
    std::vector<Index>& fill = fill_;
    fill.assign(count.begin(), count.end() - 1);
    for (Index s = 0; s < m; ++s)  // ascending s: each cell lists its segments in order
      for_cells(s, [&](Index c) { cell_segments_[static_cast<std::size_t>(fill[static_cast<std::size_t>(c)]++)] = s; });
  }

  /// The contact of one particle at `x` (index `particle`), or none.
  [[nodiscard]] std::optional<Contact<S>> query(const Vector& x, Index particle) const {
    if (cell_start_.size() < 2) return std::nullopt;
    const Vector q = (x - origin_) / cell_;
    for (int k = 0; k < S::dim; ++k)
      if (!(q[k] >= Scalar(0) && q[k] < Scalar(n_cells_[k]))) return std::nullopt;
    const IVec c = cell_of(x);
    const Index cell = c[0] + n_cells_[0] * c[1];
    typename SegmentGeometry<S>::Feature best;
    for (Index k = cell_start_[static_cast<std::size_t>(cell)]; k < cell_start_[static_cast<std::size_t>(cell) + 1]; ++k)
      SegmentGeometry<S>::keep_nearest(best, geometry_.feature(cell_segments_[static_cast<std::size_t>(k)], x));
    return geometry_.to_contact(best, particle, params_);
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
  SegmentGeometry<S> geometry_;
  Vector origin_ = Vector::Zero();
  Scalar cell_ = 1;
  IVec n_cells_ = IVec::Zero();
  std::vector<Index> cell_start_{0};
  std::vector<Index> cell_segments_;
  std::vector<Index> count_, fill_;                       // build's scratch
  mutable std::vector<std::vector<Contact<S>>> parts_;  // per-thread hits of `find`
};

/// Reference for tests: every particle against every segment, same feature rule.
template <SpaceLike S>
[[nodiscard]] std::vector<Contact<S>> find_contacts_brute_force(
    const Eigen::Ref<const typename SegmentGeometry<S>::Positions>& nodes, std::span<const Segment> segments,
    const SearchParams<typename S::Scalar>& params,
    const Eigen::Ref<const typename SegmentGeometry<S>::Positions>& x) {
  params.validate();
  SegmentGeometry<S> geo;
  geo.build(nodes, segments);
  std::vector<Contact<S>> out;
  for (Index i = 0; i < x.cols(); ++i) {
    typename SegmentGeometry<S>::Feature best;
    for (Index s = 0; s < geo.size(); ++s) SegmentGeometry<S>::keep_nearest(best, geo.feature(s, x.col(i)));
    if (auto c = geo.to_contact(best, i, params)) out.push_back(*c);
  }
  return out;
}

}  // namespace sphfem::contact
