#pragma once
/// \file
/// Contact search in 3-D (issue 20, METHOD.md §3 in three dimensions): fluid
/// particles are the contactors, the structure's quadrilateral boundary faces
/// the targets, searched on the grid of facet_search.hpp.
///
/// Feature rule (docs/3d.md), the 2-D one with faces for segments: per particle and
/// face, the candidate is the closest point of the face's bilinear surface
/// x(ξ, η) on [0, 1]², found as the nearest of the interior stationary point (a
/// Newton projection from the face's centre) and the closest points of its four
/// straight edges (which hold its corners). The nearest candidate over all faces
/// wins (smallest unsigned distance; ties to the lower face index), so a particle
/// outside one face of a thin plate never sees the opposite face. An interior
/// contact has the face's unit normal at (ξ, η); an edge or corner contact the
/// radial normal ±(x_p − x_C)/|x_p − x_C|, signed by the pseudo-normal of the edge
/// or corner (Bærentzen & Aanæs 2005): the sum of the normals of the faces that
/// share the edge, or of those that meet at the corner weighted by their angles
/// there. That sign is exact for any edge angle, acute or reflex; a face's own
/// normal is not (past an acute convex edge a point can lie behind the plane of
/// one of its faces).

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <sphfem/contact/contact_point.hpp>
#include <sphfem/contact/facet_search.hpp>
#include <sphfem/core/error.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::contact {

/// Per-face geometry at the current node positions (3-D), shared by the grid
/// search and the brute-force reference so that both classify a point identically.
template <SpaceLike S>
class FaceGeometry {
 public:
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  using Positions = Eigen::Matrix<Scalar, S::dim, Eigen::Dynamic>;
  using Facet = QuadFace;
  static_assert(S::dim == 3, "sphfem::contact::FaceGeometry: faces are 3-D quadrilaterals");

  /// One nearest-feature evaluation: distance d, (ξ, η), normal. Signed (> 0
  /// outside) once `resolved`; an edge or corner candidate from `feature` carries
  /// |d| and no normal until `resolve` gives them (the search resolves only the
  /// nearest candidate of each particle).
  struct Feature {
    Index face = -1;
    Scalar distance = std::numeric_limits<Scalar>::infinity();  ///< signed distance to the boundary, m
    Scalar xi = 0;
    Scalar eta = 0;
    Vector normal = Vector::Zero();
    Vector point = Vector::Zero();
    bool edge = false;
    bool resolved = false;
    [[nodiscard]] bool found() const { return face >= 0; }
  };

  /// Copies the faces' corners and finds which faces share each edge and each
  /// corner node. `nodes` is 3 × n_nodes (m). Throws `std::invalid_argument` for a
  /// node index out of range or a degenerate face (zero normal at its centre).
  void build(const Eigen::Ref<const Positions>& nodes, std::span<const QuadFace> faces) {
    const auto m = static_cast<Index>(faces.size());
    // The adjacency depends on the faces' nodes only: a moving structure keeps it.
    const bool same = faces_.size() == faces.size() && adjacency_nodes_ == nodes.cols() &&
                      std::equal(faces.begin(), faces.end(), faces_.begin(),
                                 [](const QuadFace& a, const QuadFace& b) { return a.nodes == b.nodes; });
    if (!same) {
      faces_.assign(faces.begin(), faces.end());
      build_adjacency(nodes.cols());
      adjacency_nodes_ = nodes.cols();
    }
    x_.resize(3, 4 * m);
    for (Index f = 0; f < m; ++f) {
      const QuadFace& q = faces_[static_cast<std::size_t>(f)];
      for (int a = 0; a < 4; ++a) {
        const Index n = q.nodes[static_cast<std::size_t>(a)];
        if (!(n >= 0 && n < nodes.cols()))
          invalid("contact::FaceGeometry", "face nodes", detail::cat("lie in [0, ", nodes.cols(), ")"),
                  detail::cat("face ", f, ": ", n));
        x_.col(4 * f + a) = nodes.col(n);
      }
      const Scalar area = tangent_xi(f, Scalar(0.5)).cross(tangent_eta(f, Scalar(0.5))).norm();
      if (!(area > Scalar(0) && std::isfinite(area)))
        invalid("contact::FaceGeometry", "face area", "be finite and > 0", detail::cat("face ", f, ": ", area));
    }
  }

  /// Number of faces.
  [[nodiscard]] Index size() const { return static_cast<Index>(faces_.size()); }
  /// Face `f`.
  [[nodiscard]] const QuadFace& face(Index f) const { return faces_[static_cast<std::size_t>(f)]; }
  /// Corner `a` (0..3) of face `f`, m.
  [[nodiscard]] Vector corner(Index f, int a) const { return x_.col(4 * f + a); }
  /// The point x(ξ, η) of face `f`, m.
  [[nodiscard]] Vector at(Index f, Scalar xi, Scalar eta) const {
    const Scalar a = Scalar(1) - xi, b = Scalar(1) - eta;
    return a * b * corner(f, 0) + xi * b * corner(f, 1) + xi * eta * corner(f, 2) + a * eta * corner(f, 3);
  }
  /// Outward unit normal of face `f` at (ξ, η).
  [[nodiscard]] Vector normal(Index f, Scalar xi, Scalar eta) const {
    return tangent_xi(f, eta).cross(tangent_eta(f, xi)).normalized();
  }
  /// The bounding box of face `f` (lowest and highest corner), m.
  [[nodiscard]] std::pair<Vector, Vector> bounds(Index f) const {
    const auto c = x_.template middleCols<4>(4 * f);
    return {c.rowwise().minCoeff(), c.rowwise().maxCoeff()};
  }
  /// The longer diagonal of face `f`, m (the grid's cell size is their mean).
  [[nodiscard]] Scalar extent(Index f) const {
    return std::max((corner(f, 2) - corner(f, 0)).norm(), (corner(f, 3) - corner(f, 1)).norm());
  }

  /// The closest point of face `f` to `x` (see the file comment) with its signed
  /// distance and normal. Always found for a face that `build` accepted.
  [[nodiscard]] Feature signed_feature(Index f, const Vector& x) const {
    Feature c = feature(f, x);
    resolve(c, x);
    return c;
  }

  /// The closest point of face `f` to `x`: an interior point resolved, an edge or
  /// corner point with its unsigned distance (`resolve` signs it).
  [[nodiscard]] Feature feature(Index f, const Vector& x) const {
    Feature best;
    Scalar best_d2 = std::numeric_limits<Scalar>::infinity();
    // Interior: Newton on ½|x(ξ, η) − x_p|² from the centre. A bilinear face is
    // a ruled surface: its Hessian is the metric plus r·x_ξη off the diagonal.
    {
      const Vector twist = corner(f, 0) - corner(f, 1) + corner(f, 2) - corner(f, 3);
      Scalar u = Scalar(0.5), v = Scalar(0.5);
      bool converged = false;
      for (int it = 0; it < 16; ++it) {
        const Vector xu = tangent_xi(f, v), xv = tangent_eta(f, u);
        const Vector r = at(f, u, v) - x;
        const Scalar gu = r.dot(xu), gv = r.dot(xv);
        const Scalar huu = xu.squaredNorm(), hvv = xv.squaredNorm(), huv = xu.dot(xv) + r.dot(twist);
        const Scalar det = huu * hvv - huv * huv;
        if (!(det > Scalar(0))) break;  // not a minimum here: an edge is nearer
        const Scalar du = -(hvv * gu - huv * gv) / det, dv = -(huu * gv - huv * gu) / det;
        u += du;
        v += dv;
        if (!(u > Scalar(-0.5) && u < Scalar(1.5) && v > Scalar(-0.5) && v < Scalar(1.5))) break;
        if (std::abs(du) + std::abs(dv) <= Scalar(64) * std::numeric_limits<Scalar>::epsilon()) {
          converged = true;
          break;
        }
      }
      if (converged && u >= Scalar(0) && u <= Scalar(1) && v >= Scalar(0) && v <= Scalar(1)) {
        const Vector p = at(f, u, v);
        best_d2 = (x - p).squaredNorm();
        best.face = f;
        best.xi = u;
        best.eta = v;
        best.point = p;
        best.normal = normal(f, u, v);
        best.distance = best.normal.dot(x - p);
        best.resolved = true;
      }
    }
    // The four edges, (0,0)→(1,0)→(1,1)→(0,1)→(0,0) in (ξ, η).
    static constexpr std::array<std::array<int, 2>, 4> ends{{{0, 1}, {1, 2}, {2, 3}, {3, 0}}};
    static constexpr std::array<std::array<int, 2>, 4> uv{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}};
    for (int e = 0; e < 4; ++e) {
      const int ia = ends[static_cast<std::size_t>(e)][0], ib = ends[static_cast<std::size_t>(e)][1];
      const Vector a = corner(f, ia), d = corner(f, ib) - a;
      const Scalar t = std::clamp((x - a).dot(d) / d.squaredNorm(), Scalar(0), Scalar(1));
      const Vector p = a + t * d;
      const Scalar d2 = (x - p).squaredNorm();
      if (!(d2 < best_d2)) continue;  // ties to the interior
      best_d2 = d2;
      const auto& A = uv[static_cast<std::size_t>(ia)];
      const auto& B = uv[static_cast<std::size_t>(ib)];
      best.face = f;
      best.xi = Scalar(A[0]) + t * Scalar(B[0] - A[0]);
      best.eta = Scalar(A[1]) + t * Scalar(B[1] - A[1]);
      best.point = p;
      best.edge = true;
      best.resolved = false;
      best.distance = std::sqrt(d2);
    }
    return best;
  }

  /// Signs an edge or corner candidate of `feature` for the point `x` it was found
  /// for: the radial normal, outward or inward by the pseudo-normal there.
  void resolve(Feature& c, const Vector& x) const {
    if (!c.found() || c.resolved) return;
    const Vector n = pseudo_normal(c.face, c.xi, c.eta);
    const Vector r = x - c.point;
    const Scalar rn = r.norm();
    const Scalar sign = n.dot(r) >= Scalar(0) ? Scalar(1) : Scalar(-1);
    c.distance = sign * rn;
    c.normal = rn > Scalar(0) ? Vector(sign * r / rn) : Vector(n.normalized());
    c.resolved = true;
  }

  /// The pseudo-normal at the point (ξ, η) on the boundary of face `f` (unnormalised):
  /// at a corner, the angle-weighted sum of the unit normals of the faces that meet
  /// at that node; on an edge, the sum of the unit normals, at that point, of the
  /// faces that share the edge.
  [[nodiscard]] Vector pseudo_normal(Index f, Scalar xi, Scalar eta) const {
    static constexpr std::array<std::array<Scalar, 2>, 4> uv{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}};
    for (int a = 0; a < 4; ++a)
      if (xi == uv[static_cast<std::size_t>(a)][0] && eta == uv[static_cast<std::size_t>(a)][1]) {
        const Index node = face(f).nodes[static_cast<std::size_t>(a)];
        Vector n = Vector::Zero();
        for (Index k = vertex_start_[static_cast<std::size_t>(node)]; k < vertex_start_[static_cast<std::size_t>(node) + 1]; ++k) {
          const auto [g, c] = vertex_faces_[static_cast<std::size_t>(k)];
          const Vector e1 = corner(g, (c + 1) % 4) - corner(g, c), e2 = corner(g, (c + 3) % 4) - corner(g, c);
          const Scalar angle = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
          const auto& p = uv[static_cast<std::size_t>(c)];
          n += angle * normal(g, p[0], p[1]);
        }
        return n;
      }
    // On edge e of f: (0,0)→(1,0) is e = 0, then counter-clockwise.
    const int e = eta == Scalar(0) ? 0 : xi == Scalar(1) ? 1 : eta == Scalar(1) ? 2 : 3;
    const Scalar t = e == 0 ? xi : e == 1 ? eta : e == 2 ? Scalar(1) - xi : Scalar(1) - eta;  // from corner e to e + 1
    Vector n = Vector::Zero();
    const auto& sharing = edge_faces_[static_cast<std::size_t>(4 * f + e)];
    for (const auto& [g, k, reversed] : sharing) {
      // The same point on g's edge k (from its corner k to k + 1), in g's (ξ, η).
      const Scalar s = reversed ? Scalar(1) - t : t;
      const auto& a = uv[static_cast<std::size_t>(k)];
      const auto& b = uv[static_cast<std::size_t>((k + 1) % 4)];
      n += normal(g, a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]));
    }
    return n;
  }

  /// Keeps the nearer of two features (ties: the lower face index).
  static void keep_nearest(Feature& best, const Feature& f) {
    if (!f.found()) return;
    const Scalar df = std::abs(f.distance), db = std::abs(best.distance);
    if (!best.found() || df < db || (df == db && f.face < best.face)) best = f;
  }

  /// Turns the nearest feature of the point `x` into a contact when it qualifies:
  /// g = d − r_c < margin and d ≥ −max_depth.
  [[nodiscard]] std::optional<Contact<S>> to_contact(Feature f, Index particle, const SearchParams<Scalar>& p,
                                                     const Vector& x) const {
    if (!f.found()) return std::nullopt;
    resolve(f, x);
    const Scalar g = f.distance - p.contact_radius;
    if (!(g < p.margin) || f.distance < -p.max_depth) return std::nullopt;
    Contact<S> c;
    c.particle = particle;
    c.face = f.face;
    c.node = face(f.face).nodes;
    c.xi = f.xi;
    c.eta = f.eta;
    c.normal = f.normal;
    c.point = f.point;
    c.gap = g;
    c.edge = f.edge;
    return c;
  }

 private:
  // ∂x/∂ξ at η and ∂x/∂η at ξ (each linear in the other coordinate).
  [[nodiscard]] Vector tangent_xi(Index f, Scalar eta) const {
    return (Scalar(1) - eta) * (corner(f, 1) - corner(f, 0)) + eta * (corner(f, 2) - corner(f, 3));
  }
  [[nodiscard]] Vector tangent_eta(Index f, Scalar xi) const {
    return (Scalar(1) - xi) * (corner(f, 3) - corner(f, 0)) + xi * (corner(f, 2) - corner(f, 1));
  }

  // For each face edge (4f + e), the faces sharing it (itself included) with
  // their edge index and whether they run it the other way; for each node, the
  // (face, corner) pairs that meet there.
  void build_adjacency(Index n_nodes) {
    const auto m = faces_.size();
    std::map<std::pair<Index, Index>, std::vector<std::array<Index, 2>>> by_edge;
    for (std::size_t f = 0; f < m; ++f)
      for (int e = 0; e < 4; ++e) {
        const Index a = faces_[f].nodes[static_cast<std::size_t>(e)], b = faces_[f].nodes[static_cast<std::size_t>((e + 1) % 4)];
        by_edge[{std::min(a, b), std::max(a, b)}].push_back({static_cast<Index>(f), e});
      }
    edge_faces_.assign(4 * m, {});
    for (std::size_t f = 0; f < m; ++f)
      for (int e = 0; e < 4; ++e) {
        const Index a = faces_[f].nodes[static_cast<std::size_t>(e)], b = faces_[f].nodes[static_cast<std::size_t>((e + 1) % 4)];
        for (const auto& [g, k] : by_edge[{std::min(a, b), std::max(a, b)}])
          edge_faces_[4 * f + static_cast<std::size_t>(e)].push_back(
              {g, static_cast<int>(k), faces_[static_cast<std::size_t>(g)].nodes[static_cast<std::size_t>(k)] != a});
      }
    vertex_start_.assign(static_cast<std::size_t>(n_nodes) + 1, 0);
    for (const QuadFace& q : faces_)
      for (Index node : q.nodes)
        if (node >= 0 && node < n_nodes) ++vertex_start_[static_cast<std::size_t>(node) + 1];
    for (Index k = 0; k < n_nodes; ++k) vertex_start_[static_cast<std::size_t>(k) + 1] += vertex_start_[static_cast<std::size_t>(k)];
    vertex_faces_.resize(static_cast<std::size_t>(vertex_start_.back()));
    std::vector<Index> fill(vertex_start_.begin(), vertex_start_.end() - 1);
    for (std::size_t f = 0; f < m; ++f)
      for (int c = 0; c < 4; ++c) {
        const Index node = faces_[f].nodes[static_cast<std::size_t>(c)];
        if (node >= 0 && node < n_nodes)
          vertex_faces_[static_cast<std::size_t>(fill[static_cast<std::size_t>(node)]++)] = {static_cast<Index>(f), c};
      }
  }

  struct EdgeShare {
    Index face;     // a face that has this edge
    int edge;       // its edge index there
    bool reversed;  // whether it runs the edge from the other end
  };
  std::vector<QuadFace> faces_;
  Positions x_;  // 3 × 4m: the corners of face f in columns 4f … 4f + 3
  std::vector<std::vector<EdgeShare>> edge_faces_;
  std::vector<Index> vertex_start_;
  std::vector<std::pair<Index, int>> vertex_faces_;
  Index adjacency_nodes_ = -1;  // the node count the adjacency was built for
};

/// Grid search of particles against quadrilateral faces (3-D). Build once per
/// structure configuration, then query any number of particle sets.
template <SpaceLike S>
using FaceSearch = FacetSearch<S, FaceGeometry<S>>;

/// Reference for tests: every particle against every face, same feature rule.
template <SpaceLike S>
[[nodiscard]] std::vector<Contact<S>> find_face_contacts_brute_force(
    const Eigen::Ref<const typename FaceGeometry<S>::Positions>& nodes, std::span<const QuadFace> faces,
    const SearchParams<typename S::Scalar>& params, const Eigen::Ref<const typename FaceGeometry<S>::Positions>& x) {
  return find_facet_contacts_brute_force<S, FaceGeometry<S>>(nodes, faces, params, x);
}

}  // namespace sphfem::contact
