#pragma once
/// \file
/// Penetration measured as crossing: which side of the structure's boundary each
/// particle is on, followed by particle id from one observed state to the next.
///
/// The distance to the nearest face cannot see a particle that went right through
/// a thin plate in one step (it ends outside, near the far face), and it never
/// exceeds half the thickness. Here each boundary segment and each particle move
/// linearly between two observed states (a step); the particle crossed the segment
/// when, at some fraction τ ∈ [0, 1] of the step, it lies on the moving segment,
/// i.e. the cross product  (x_B − x_A) × (x_p − x_A)  changes sign at τ with the
/// projection inside the segment. The test is in relative motion, so a plate that
/// sweeps over a resting particle counts as well. Independently, each particle at
/// the end of the step is classified inside or outside the closed boundary by
/// ray casting (even–odd rule), with no depth limit.
///
/// The boundary is the structure's closed outline, counter-clockwise (outward
/// normal (t_y, −t_x) of a → b), as `fem::Mesh::boundary_segments` gives it.

#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include <sphfem/core/error.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::contact {

/// A boundary segment type: node indices `a` → `b` (`contact::Segment`, `fem::Segment`).
template <class T>
concept BoundaryEdge = requires(const T& e) {
  { e.a } -> std::convertible_to<Index>;
  { e.b } -> std::convertible_to<Index>;
};

/// One crossing of the boundary by one particle during one observed step.
template <class Scalar>
struct Crossing {
  Index id = 0;        ///< particle id (`sph::Particles::id`, stable across reorders)
  Index segment = 0;   ///< boundary segment crossed
  Scalar tau = 0;      ///< fraction of the step at the crossing, ∈ [0, 1]
  bool inward = true;  ///< true: from outside to inside the boundary
};

/// What one `CrossingDetector::observe` found.
template <class Scalar>
struct CrossingReport {
  std::vector<Crossing<Scalar>> crossings;  ///< crossings since the previous state, ascending id then τ
  std::vector<Index> inside;                ///< ids of the particles inside the boundary now, ascending
};

/// Follows particles by id against a moving closed boundary (2-D). Call
/// `observe` once with the initial state, then after every step. Keeps running
/// totals. Cost per call: O(particles), plus O(segments) for each particle whose
/// path meets the box swept by the boundary.
template <SpaceLike S>
class CrossingDetector {
 public:
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  using Positions = Eigen::Matrix<Scalar, S::dim, Eigen::Dynamic>;
  static_assert(S::dim == 2, "sphfem::contact::CrossingDetector: the boundary is a 2-D closed polygon");

  /// Records the state: `nodes` (D × n_nodes, m) of the boundary `segments`,
  /// particle positions `x` (D × n, m) and their `ids` (n, ≥ 0, unique). From
  /// the second call on, reports the crossings since the previous call (a
  /// particle first seen now has no path and cannot cross) and the particles
  /// inside now. Throws `std::invalid_argument` when the sizes disagree, an id is
  /// negative or repeated, a node index is out of range, or the segments differ
  /// from the previous call's.
  template <BoundaryEdge E, class Ids>
  CrossingReport<Scalar> observe(const Eigen::Ref<const Positions>& nodes, std::span<const E> segments,
                                 const Eigen::Ref<const Positions>& x, const Ids& ids) {
    const Index n = x.cols();
    require(static_cast<Index>(ids.size()) == n, "contact::CrossingDetector::observe", "ids.size()",
            detail::cat("equal the number of particles ", n), ids.size());
    std::vector<Index>& a = a_now_;  // kept with their capacity: a call every step
    std::vector<Index>& b = b_now_;
    a.resize(segments.size());
    b.resize(segments.size());
    for (std::size_t s = 0; s < segments.size(); ++s) {
      a[s] = static_cast<Index>(segments[s].a);
      b[s] = static_cast<Index>(segments[s].b);
      if (!(a[s] >= 0 && a[s] < nodes.cols() && b[s] >= 0 && b[s] < nodes.cols()))
        invalid("contact::CrossingDetector::observe", "segment nodes", detail::cat("lie in [0, ", nodes.cols(), ")"),
                detail::cat("segment ", s, ": ", a[s], ", ", b[s]));
    }
    const bool first = !started_;
    if (!first)
      require(a == a_ && b == b_ && nodes.cols() == nodes_.cols(), "contact::CrossingDetector::observe", "segments",
              "be the same boundary as in the previous call", detail::cat(segments.size(), " segments"));
    Index max_id = -1;
    for (Index i = 0; i < n; ++i) {
      const Index id = static_cast<Index>(ids[i]);
      if (id < 0) invalid("contact::CrossingDetector::observe", "ids", "be >= 0", detail::cat("ids[", i, "] = ", id));
      max_id = std::max(max_id, id);
    }
    // Previous positions by id; `seen` marks ids that had one.
    std::vector<char>& now = now_;
    now.assign(static_cast<std::size_t>(max_id + 1), 0);
    CrossingReport<Scalar> report;
    if (!first) {
      const Box swept = box_of(nodes_).merged(box_of(nodes));
      for (Index i = 0; i < n; ++i) {
        const Index id = static_cast<Index>(ids[i]);
        if (now[static_cast<std::size_t>(id)])
          invalid("contact::CrossingDetector::observe", "ids", "be unique", detail::cat("id ", id, " twice"));
        now[static_cast<std::size_t>(id)] = 1;
        if (id >= static_cast<Index>(seen_.size()) || !seen_[static_cast<std::size_t>(id)]) continue;
        const Vector p0 = x_prev_.col(id), p1 = x.col(i);
        if (!swept.overlaps(Box{p0.cwiseMin(p1), p0.cwiseMax(p1)})) continue;
        for (std::size_t s = 0; s < a.size(); ++s)
          crossings_of(id, static_cast<Index>(s), nodes_.col(a[s]), nodes_.col(b[s]), nodes.col(a[s]), nodes.col(b[s]),
                       p0, p1, report.crossings);
      }
      std::sort(report.crossings.begin(), report.crossings.end(), [](const auto& l, const auto& r) {
        return l.id != r.id ? l.id < r.id : (l.tau != r.tau ? l.tau < r.tau : l.segment < r.segment);
      });
    } else {
      for (Index i = 0; i < n; ++i) {
        const Index id = static_cast<Index>(ids[i]);
        if (now[static_cast<std::size_t>(id)])
          invalid("contact::CrossingDetector::observe", "ids", "be unique", detail::cat("id ", id, " twice"));
        now[static_cast<std::size_t>(id)] = 1;
      }
    }
    const Box here = box_of(nodes);
    for (Index i = 0; i < n; ++i)
      if (here.contains(x.col(i)) && inside_polygon(nodes, a, b, x.col(i))) report.inside.push_back(static_cast<Index>(ids[i]));
    std::sort(report.inside.begin(), report.inside.end());

    // Keep this state for the next call.
    x_prev_.resize(S::dim, max_id + 1);
    seen_.assign(static_cast<std::size_t>(max_id + 1), 0);
    for (Index i = 0; i < n; ++i) {
      const Index id = static_cast<Index>(ids[i]);
      x_prev_.col(id) = x.col(i);
      seen_[static_cast<std::size_t>(id)] = 1;
    }
    nodes_ = nodes;
    a_.swap(a_now_);
    b_.swap(b_now_);
    started_ = true;
    if (!first) ++steps_;
    crossings_ += static_cast<long long>(report.crossings.size());
    inside_ += static_cast<long long>(report.inside.size());
    for (const auto& c : report.crossings)
      if (particles_crossed_.empty() || particles_crossed_.back() != c.id) particles_crossed_.push_back(c.id);
    std::sort(particles_crossed_.begin(), particles_crossed_.end());
    particles_crossed_.erase(std::unique(particles_crossed_.begin(), particles_crossed_.end()), particles_crossed_.end());
    return report;
  }

  /// The same for a coupled pair after a step: `fluid`'s particles (by id)
  /// against `structure`'s deformed boundary (`node_position`, `num_nodes`,
  /// `boundary_segments`, as `fem::Solver` offers them).
  template <class Fluid, class Structure>
  CrossingReport<Scalar> observe(const Fluid& fluid, const Structure& structure) {
    scratch_.resize(S::dim, structure.num_nodes());
    for (Index q = 0; q < structure.num_nodes(); ++q) scratch_.col(q) = structure.node_position(q);
    const auto& segments = structure.boundary_segments();
    const auto& pa = fluid.particles();
    return observe(scratch_, std::span(segments), pa.x(), pa.id());
  }

  /// Writes or reads (`Ar::loading`, sphfem/io/checkpoint.hpp) the previous call's
  /// boundary and particle positions by id and the totals: a restarted run sees the
  /// crossings of its first step as the uninterrupted run does.
  template <class Ar>
  void serialize(Ar& ar) {
    ar(started_, nodes_, a_, b_, x_prev_, seen_, steps_, crossings_, inside_, particles_crossed_);
  }

  /// Steps observed (calls after the first).
  [[nodiscard]] long long steps() const { return steps_; }
  /// Boundary crossings summed over all steps.
  [[nodiscard]] long long total_crossings() const { return crossings_; }
  /// Particle-states inside the boundary, summed over all calls (the first included).
  [[nodiscard]] long long total_inside() const { return inside_; }
  /// Ids of every particle that crossed at least once, ascending.
  [[nodiscard]] const std::vector<Index>& particles_crossed() const { return particles_crossed_; }

  /// Whether a point lies inside the closed boundary (even–odd ray casting along +x).
  template <BoundaryEdge E>
  [[nodiscard]] static bool inside(const Eigen::Ref<const Positions>& nodes, std::span<const E> segments,
                                   const Vector& p) {
    std::vector<Index> a, b;
    for (const auto& e : segments) {
      a.push_back(static_cast<Index>(e.a));
      b.push_back(static_cast<Index>(e.b));
    }
    return inside_polygon(nodes, a, b, p);
  }

 private:
  struct Box {
    Vector lo, hi;
    [[nodiscard]] Box merged(const Box& o) const { return {lo.cwiseMin(o.lo), hi.cwiseMax(o.hi)}; }
    [[nodiscard]] bool overlaps(const Box& o) const {
      return (lo.array() <= o.hi.array()).all() && (o.lo.array() <= hi.array()).all();
    }
    [[nodiscard]] bool contains(const Vector& p) const {
      return (lo.array() <= p.array()).all() && (p.array() <= hi.array()).all();
    }
  };
  [[nodiscard]] static Box box_of(const Eigen::Ref<const Positions>& nodes) {
    if (nodes.cols() == 0) return {Vector::Constant(1), Vector::Constant(-1)};  // overlaps nothing
    return {nodes.rowwise().minCoeff(), nodes.rowwise().maxCoeff()};
  }

  [[nodiscard]] static Scalar cross(const Vector& u, const Vector& v) { return u.x() * v.y() - u.y() * v.x(); }

  // Even–odd rule: count the edges that a ray from p along +x crosses (each edge
  // taken half-open in y, so a ray through a vertex counts it once).
  [[nodiscard]] static bool inside_polygon(const Eigen::Ref<const Positions>& nodes, const std::vector<Index>& a,
                                           const std::vector<Index>& b, const Vector& p) {
    bool in = false;
    for (std::size_t s = 0; s < a.size(); ++s) {
      const Vector u = nodes.col(a[s]), v = nodes.col(b[s]);
      if ((u.y() > p.y()) == (v.y() > p.y())) continue;
      const Scalar x_at = u.x() + (p.y() - u.y()) * (v.x() - u.x()) / (v.y() - u.y());
      if (x_at > p.x()) in = !in;
    }
    return in;
  }

  // Roots in [0, 1] of f(τ) = (B − A) × (P − A) with A, B, P linear in τ; each
  // sign change with the projection s ∈ [0, 1) on the segment is a crossing.
  // (Half-open in s: a path through a shared vertex crosses one segment, not two.)
  static void crossings_of(Index id, Index seg, const Vector& a0, const Vector& b0, const Vector& a1, const Vector& b1,
                           const Vector& p0, const Vector& p1, std::vector<Crossing<Scalar>>& out) {
    const Vector e0 = b0 - a0, de = (b1 - a1) - e0;
    const Vector r0 = p0 - a0, dr = (p1 - a1) - r0;
    const Scalar c0 = cross(e0, r0);
    const Scalar c1 = cross(e0, dr) + cross(de, r0);
    const Scalar c2 = cross(de, dr);
    auto f = [&](Scalar t) { return c0 + t * (c1 + t * c2); };
    // Candidate roots, then keep those where f changes sign (touching is not crossing).
    Scalar roots[2];
    int nr = 0;
    const Scalar scale = std::abs(c0) + std::abs(c1) + std::abs(c2);
    if (!(scale > Scalar(0))) return;  // particle on the segment's line all step: no side to change
    if (std::abs(c2) <= std::numeric_limits<Scalar>::epsilon() * scale) {
      if (c1 != Scalar(0)) roots[nr++] = -c0 / c1;
    } else {
      const Scalar disc = c1 * c1 - 4 * c2 * c0;
      if (disc < Scalar(0)) return;
      const Scalar sq = std::sqrt(disc);
      const Scalar q = Scalar(-0.5) * (c1 + (c1 >= Scalar(0) ? sq : -sq));  // stable pair of roots
      if (!(sq > Scalar(0))) return;  // double root: the particle touches the line, never changes side
      if (q != Scalar(0)) roots[nr++] = c0 / q;
      roots[nr++] = q / c2;
      if (nr == 2 && roots[0] > roots[1]) std::swap(roots[0], roots[1]);
    }
    for (int k = 0; k < nr; ++k) {
      const Scalar t = roots[k];
      if (!(t >= Scalar(0) && t <= Scalar(1))) continue;
      // Side just before and after t (inside [0, 1]), f >= 0 counting as inside:
      // a particle that ends a step on the line has crossed, and the step that
      // takes it back out crosses again.
      const Scalar lo = k > 0 ? Scalar(0.5) * (roots[k - 1] + t) : Scalar(0);
      const Scalar hi = k + 1 < nr ? Scalar(0.5) * (t + roots[k + 1]) : Scalar(1);
      const bool in_lo = f(std::max(Scalar(0), lo)) >= Scalar(0), in_hi = f(std::min(Scalar(1), hi)) >= Scalar(0);
      if (in_lo == in_hi) continue;
      const Vector e = e0 + t * de, r = r0 + t * dr;
      const Scalar ee = e.squaredNorm();
      if (!(ee > Scalar(0))) continue;
      const Scalar s = r.dot(e) / ee;
      if (!(s >= Scalar(0) && s < Scalar(1))) continue;
      // Outside is n·r > 0 with n = (e_y, −e_x), i.e. f < 0.
      out.push_back({.id = id, .segment = seg, .tau = t, .inward = in_hi});
    }
  }

  bool started_ = false;
  Positions nodes_;
  std::vector<Index> a_, b_;
  std::vector<Index> a_now_, b_now_;  // observe's scratch: this call's boundary
  std::vector<char> now_;             // observe's scratch: ids seen in this call
  Positions x_prev_;
  std::vector<char> seen_;
  long long steps_ = 0, crossings_ = 0, inside_ = 0;
  std::vector<Index> particles_crossed_;
  Positions scratch_;  // node positions for the coupled-pair overload
};

}  // namespace sphfem::contact
