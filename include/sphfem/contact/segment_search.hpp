#pragma once
/// \file
/// Contact search in 2-D (paper §3, METHOD.md §3): fluid particles are the
/// contactors, the structure's boundary edges the target segments, searched on
/// the grid of facet_search.hpp.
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
#include <utility>
#include <span>
#include <vector>

#include <Eigen/Core>

#include <sphfem/contact/contact_point.hpp>
#include <sphfem/contact/facet_search.hpp>
#include <sphfem/core/error.hpp>
#include <sphfem/core/parallel.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::contact {

/// Per-segment geometry at the current node positions, shared by the grid search
/// and the brute-force reference so that both classify a point identically.
template <SpaceLike S>
class SegmentGeometry {
 public:
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  using Positions = Eigen::Matrix<Scalar, S::dim, Eigen::Dynamic>;
  using Facet = Segment;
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
  /// The bounding box of segment `s` (lowest and highest corner), m.
  [[nodiscard]] std::pair<Vector, Vector> bounds(Index s) const {
    const Vector a = start(s), b = end(s);
    return {a.cwiseMin(b), a.cwiseMax(b)};
  }
  /// The length of segment `s` from its end points, m (the grid's cell size is their mean).
  [[nodiscard]] Scalar extent(Index s) const { return (end(s) - start(s)).norm(); }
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
  [[nodiscard]] std::optional<Contact<S>> to_contact(const Feature& f, Index particle, const SearchParams<Scalar>& p,
                                                     const Vector& /*x: a segment's features come signed*/) const {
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

/// Grid search of particles against segments (facet_search.hpp). Build once per
/// structure configuration, then query any number of particle sets.
template <SpaceLike S>
using SegmentSearch = FacetSearch<S, SegmentGeometry<S>>;

/// Reference for tests: every particle against every segment, same feature rule.
template <SpaceLike S>
[[nodiscard]] std::vector<Contact<S>> find_contacts_brute_force(
    const Eigen::Ref<const typename SegmentGeometry<S>::Positions>& nodes, std::span<const Segment> segments,
    const SearchParams<typename S::Scalar>& params,
    const Eigen::Ref<const typename SegmentGeometry<S>::Positions>& x) {
  return find_facet_contacts_brute_force<S, SegmentGeometry<S>>(nodes, segments, params, x);
}

}  // namespace sphfem::contact
