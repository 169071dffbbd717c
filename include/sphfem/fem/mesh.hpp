#pragma once
/// \file
/// Meshes of 4-node quadrilaterals (2-D) or 8-node hexahedra (3-D): general
/// node/element input, structured rectangle and block meshers, and the boundary
/// that contact uses: segments (2-D) or quadrilateral faces (3-D), each oriented
/// so that its normal points out of the body.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <sphfem/core/error.hpp>
#include <sphfem/core/space.hpp>
#include <sphfem/fem/elements/hex.hpp>

namespace sphfem::fem {

/// A boundary edge from node `a` to node `b`. Segments run counter-clockwise
/// around the body, so the outward unit normal of `a -> b` is `(t_y, -t_x)` for
/// the unit tangent `t = (x_b - x_a)/|x_b - x_a|` (the body lies on the left).
struct Segment {
  Index a = 0;  ///< first node
  Index b = 0;  ///< second node
};

/// A boundary face of a hexahedral mesh (3-D): four nodes ordered so that, with
/// the bilinear map x(ξ, η) = (1−ξ)(1−η) x₀ + ξ(1−η) x₁ + ξη x₂ + (1−ξ)η x₃ on
/// [0, 1]², the normal ∂x/∂ξ × ∂x/∂η points out of the body.
struct BoundaryFace {
  std::array<Index, 4> nodes{};  ///< the face's nodes, counter-clockwise seen from outside
};

/// The six faces of a hexahedron in VTK node order, each as local node indices
/// counter-clockwise seen from outside (the order `BoundaryFace` needs).
inline constexpr std::array<std::array<int, 4>, 6> hex_faces{
    {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 4, 7, 3}, {1, 2, 6, 5}}};

/// Edges of a structured rectangle, in its own (unrotated) axes.
enum class Edge { bottom, right, top, left };

/// A mesh of 4-node quadrilaterals (2-D) or 8-node hexahedra (3-D). Nodes are
/// the columns of `nodes` (reference positions, m); a quad lists its 4 nodes
/// counter-clockwise, a hexahedron its 8 in VTK's order (the face ζ = −1
/// counter-clockwise seen from +ζ, then the face above it in the same order).
/// Throws `std::invalid_argument` on a node index out of range or an element
/// whose Jacobian is not > 0 at every corner (zero area or volume, inverted,
/// bow-tie).
template <SpaceLike S>
class Mesh {
 public:
  static_assert(S::dim == 2 || S::dim == 3, "sphfem::fem::Mesh: 2-D quadrilaterals or 3-D hexahedra");
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  /// Node positions, `dim x n` (m).
  using NodeMatrix = Eigen::Matrix<Scalar, S::dim, Eigen::Dynamic>;
  /// Nodes per element: 4 (quad) or 8 (hexahedron).
  static constexpr int cell_nodes = S::dim == 2 ? 4 : 8;
  /// The node indices of one element.
  using Cell = std::array<Index, cell_nodes>;
  /// The 2-D name of `Cell` (four node indices, counter-clockwise).
  using Quad = Cell;

  /// Builds and validates a mesh from nodes and elements.
  Mesh(NodeMatrix nodes, std::vector<Cell> elements)
      : nodes_(std::move(nodes)), elements_(std::move(elements)) {
    require(nodes_.cols() > 0, "fem::Mesh", "nodes", "be non-empty", nodes_.cols());
    require(!elements_.empty(), "fem::Mesh", "elements", "be non-empty", elements_.size());
    Scalar size = (nodes_.rowwise().maxCoeff() - nodes_.rowwise().minCoeff()).norm();
    for (std::size_t e = 0; e < elements_.size(); ++e) {
      for (Index n : elements_[e])
        require(n >= 0 && n < nodes_.cols(), "fem::Mesh", sphfem::detail::cat("element ", e, " node"),
                sphfem::detail::cat("be in [0, ", nodes_.cols(), ")"), n);
      if constexpr (S::dim == 3) {
        // The trilinear map's Jacobian at each corner: > 0 at all eight means the
        // hexahedron is not inverted there (its faces may still be warped).
        Eigen::Matrix<Scalar, 3, 8> X;
        for (int a = 0; a < 8; ++a) X.col(a) = nodes_.col(elements_[e][static_cast<std::size_t>(a)]);
        for (int k = 0; k < 8; ++k) {
          const auto& c = detail::hex_corners[static_cast<std::size_t>(k)];
          const Scalar det = (X * detail::hex_shape_derivatives(Scalar(c[0]), Scalar(c[1]), Scalar(c[2]))).determinant();
          require(det > Scalar(1e-12) * size * size * size, "fem::Mesh", sphfem::detail::cat("element ", e, " corner Jacobian"),
                  "be > 0 (VTK node order, not inverted, non-degenerate)", det);
        }
      } else {
        // Corner Jacobians of a bilinear quad are twice the corner triangle areas;
        // all four > 0 means the element is convex and counter-clockwise.
        for (int k = 0; k < 4; ++k) {
          const Vector p = nodes_.col(elements_[e][k]);
          const Vector q = nodes_.col(elements_[e][(k + 1) % 4]);
          const Vector r = nodes_.col(elements_[e][(k + 3) % 4]);
          const Vector d1 = q - p, d2 = r - p;
          const Scalar twice_area = d1.x() * d2.y() - d1.y() * d2.x();
          require(twice_area > Scalar(1e-12) * size * size, "fem::Mesh",
                  sphfem::detail::cat("element ", e, " corner area"),
                  "be > 0 (counter-clockwise, convex, non-degenerate)", twice_area / 2);
        }
      }
    }
    if constexpr (S::dim == 2) build_boundary();
    else build_faces();
  }

  /// Number of nodes.
  [[nodiscard]] Index num_nodes() const { return nodes_.cols(); }
  /// Number of elements.
  [[nodiscard]] Index num_elements() const { return static_cast<Index>(elements_.size()); }
  /// Reference position of node `n`, m.
  [[nodiscard]] Vector node(Index n) const { return nodes_.col(n); }
  /// All reference positions, `dim x n`, m.
  [[nodiscard]] const NodeMatrix& nodes() const { return nodes_; }
  /// Node indices of element `e`.
  [[nodiscard]] const Cell& element(Index e) const { return elements_[static_cast<std::size_t>(e)]; }
  /// All elements.
  [[nodiscard]] const std::vector<Cell>& elements() const { return elements_; }
  /// Boundary edges, each loop counter-clockwise and chained (`b` of one is `a` of
  /// the next); 2-D only (empty in 3-D).
  [[nodiscard]] const std::vector<Segment>& boundary_segments() const { return boundary_; }
  /// Boundary faces (the hexahedra's faces that no other hexahedron shares),
  /// oriented outward, in element order; 3-D only (empty in 2-D).
  [[nodiscard]] const std::vector<BoundaryFace>& boundary_faces() const { return faces_; }

  /// The node nearest to `x` in the reference configuration.
  [[nodiscard]] Index nearest_node(const Vector& x) const {
    Index best = 0;
    Scalar d2 = std::numeric_limits<Scalar>::max();
    for (Index n = 0; n < num_nodes(); ++n) {
      const Scalar d = (nodes_.col(n) - x).squaredNorm();
      if (d < d2) { d2 = d; best = n; }
    }
    return best;
  }

  /// Nodes within `tol` (m) of the line through `p` with direction `d`
  /// (reference configuration), sorted along `d`.
  [[nodiscard]] std::vector<Index> nodes_on_line(const Vector& p, const Vector& d, Scalar tol) const {
    const Vector t = d.normalized();
    std::vector<std::pair<Scalar, Index>> hits;
    for (Index n = 0; n < num_nodes(); ++n) {
      const Vector r = nodes_.col(n) - p;
      if ((r - r.dot(t) * t).norm() <= tol) hits.emplace_back(r.dot(t), n);
    }
    std::sort(hits.begin(), hits.end());
    std::vector<Index> out;
    for (const auto& h : hits) out.push_back(h.second);
    return out;
  }

 private:
  void build_boundary() {
    // An edge is on the boundary when no other element uses it (in either direction).
    std::map<std::pair<Index, Index>, int> count;
    for (const Quad& q : elements_)
      for (int k = 0; k < 4; ++k) {
        Index a = q[k], b = q[(k + 1) % 4];
        ++count[{std::min(a, b), std::max(a, b)}];
      }
    std::vector<Segment> open;
    for (const Quad& q : elements_)
      for (int k = 0; k < 4; ++k) {
        Index a = q[k], b = q[(k + 1) % 4];
        if (count[{std::min(a, b), std::max(a, b)}] == 1) open.push_back({a, b});
      }
    // Chain the segments into loops: start of each loop = lowest remaining index.
    std::map<Index, std::size_t> from;
    for (std::size_t i = 0; i < open.size(); ++i) from[open[i].a] = i;
    std::vector<bool> used(open.size(), false);
    for (std::size_t s = 0; s < open.size(); ++s) {
      if (used[s]) continue;
      std::size_t i = s;
      while (!used[i]) {
        used[i] = true;
        boundary_.push_back(open[i]);
        auto it = from.find(open[i].b);
        if (it == from.end()) break;
        i = it->second;
      }
    }
  }

  void build_faces() {
    // A face is on the boundary when no other hexahedron has the same four nodes.
    auto key = [](std::array<Index, 4> n) {
      std::sort(n.begin(), n.end());
      return n;
    };
    std::map<std::array<Index, 4>, int> count;
    for (const Cell& c : elements_)
      for (const auto& f : hex_faces) ++count[key({c[f[0]], c[f[1]], c[f[2]], c[f[3]]})];
    for (const Cell& c : elements_)
      for (const auto& f : hex_faces) {
        const std::array<Index, 4> n{c[f[0]], c[f[1]], c[f[2]], c[f[3]]};
        if (count[key(n)] == 1) faces_.push_back({n});
      }
  }

  NodeMatrix nodes_;
  std::vector<Cell> elements_;
  std::vector<Segment> boundary_;
  std::vector<BoundaryFace> faces_;
};

/// Parameters of a structured `nx x ny` rectangle of quads: corner `origin`,
/// `width` along the rectangle's x axis and `height` along its y axis (m),
/// rotated by `angle` (rad, counter-clockwise) about `origin`.
template <SpaceLike S>
struct Rectangle {
  typename S::Vector origin = S::Vector::Zero();  ///< lower-left corner before rotation, m
  typename S::Scalar width = 1;                   ///< extent along local x, m (> 0)
  typename S::Scalar height = 1;                  ///< extent along local y, m (> 0)
  Index nx = 1;                                   ///< elements along local x (>= 1)
  Index ny = 1;                                   ///< elements along local y (>= 1)
  typename S::Scalar angle = 0;                   ///< rotation about `origin`, rad

  /// Node index of grid point `(i, j)`, `0 <= i <= nx`, `0 <= j <= ny`.
  [[nodiscard]] Index node(Index i, Index j) const { return i + j * (nx + 1); }

  /// Nodes on one edge, in increasing local coordinate.
  [[nodiscard]] std::vector<Index> edge_nodes(Edge e) const {
    std::vector<Index> out;
    if (e == Edge::bottom || e == Edge::top)
      for (Index i = 0; i <= nx; ++i) out.push_back(node(i, e == Edge::bottom ? 0 : ny));
    else
      for (Index j = 0; j <= ny; ++j) out.push_back(node(e == Edge::left ? 0 : nx, j));
    return out;
  }

  /// Throws `std::invalid_argument` on a bad size or count.
  void validate() const {
    require_positive(width, "fem::Rectangle", "width");
    require_positive(height, "fem::Rectangle", "height");
    require(nx >= 1, "fem::Rectangle", "nx", "be >= 1", nx);
    require(ny >= 1, "fem::Rectangle", "ny", "be >= 1", ny);
  }
};

/// Meshes a rectangle with `nx x ny` counter-clockwise quads; node `(i, j)` is
/// `i + j (nx + 1)`. Throws `std::invalid_argument` on bad parameters.
template <SpaceLike S>
[[nodiscard]] Mesh<S> make_rectangle(const Rectangle<S>& r) {
  r.validate();
  using Scalar = typename S::Scalar;
  typename Mesh<S>::NodeMatrix x(2, (r.nx + 1) * (r.ny + 1));
  const Scalar c = std::cos(r.angle), s = std::sin(r.angle);
  for (Index j = 0; j <= r.ny; ++j)
    for (Index i = 0; i <= r.nx; ++i) {
      const Scalar lx = r.width * Scalar(i) / Scalar(r.nx), ly = r.height * Scalar(j) / Scalar(r.ny);
      x(0, r.node(i, j)) = r.origin.x() + c * lx - s * ly;
      x(1, r.node(i, j)) = r.origin.y() + s * lx + c * ly;
    }
  std::vector<typename Mesh<S>::Quad> q;
  for (Index j = 0; j < r.ny; ++j)
    for (Index i = 0; i < r.nx; ++i)
      q.push_back({r.node(i, j), r.node(i + 1, j), r.node(i + 1, j + 1), r.node(i, j + 1)});
  return Mesh<S>(std::move(x), std::move(q));
}

/// Faces of a structured block, in its own axes: `x_lo` is the face x = origin.x, and so on.
enum class Face { x_lo, x_hi, y_lo, y_hi, z_lo, z_hi };

/// Parameters of a structured `nx x ny x nz` block of hexahedra (3-D): corner
/// `origin` and edge lengths `size` along x, y, z (m).
template <SpaceLike S>
struct Block {
  static_assert(S::dim == 3, "sphfem::fem::Block is a 3-D mesher");
  typename S::Vector origin = S::Vector::Zero();    ///< lowest corner, m
  typename S::Vector size = S::Vector::Ones();      ///< edge lengths, m (each > 0)
  Index nx = 1;                                     ///< elements along x (>= 1)
  Index ny = 1;                                     ///< elements along y (>= 1)
  Index nz = 1;                                     ///< elements along z (>= 1)

  /// Node index of grid point `(i, j, k)`: `i + (nx + 1) (j + (ny + 1) k)`.
  [[nodiscard]] Index node(Index i, Index j, Index k) const { return i + (nx + 1) * (j + (ny + 1) * k); }

  /// The nodes of one face, in grid order.
  [[nodiscard]] std::vector<Index> face_nodes(Face f) const {
    std::vector<Index> out;
    for (Index k = 0; k <= nz; ++k)
      for (Index j = 0; j <= ny; ++j)
        for (Index i = 0; i <= nx; ++i) {
          const bool on = (f == Face::x_lo && i == 0) || (f == Face::x_hi && i == nx) || (f == Face::y_lo && j == 0) ||
                          (f == Face::y_hi && j == ny) || (f == Face::z_lo && k == 0) || (f == Face::z_hi && k == nz);
          if (on) out.push_back(node(i, j, k));
        }
    return out;
  }

  /// Throws `std::invalid_argument` on a bad size or count.
  void validate() const {
    for (int a = 0; a < 3; ++a)
      require(std::isfinite(double(size[a])) && size[a] > 0, "fem::Block", sphfem::detail::cat("size[", a, "]"),
              "be finite and > 0", size[a]);
    require(nx >= 1, "fem::Block", "nx", "be >= 1", nx);
    require(ny >= 1, "fem::Block", "ny", "be >= 1", ny);
    require(nz >= 1, "fem::Block", "nz", "be >= 1", nz);
  }
};

/// Meshes a block with `nx x ny x nz` hexahedra in VTK node order; node
/// `(i, j, k)` is `Block::node(i, j, k)`. Throws `std::invalid_argument` on bad parameters.
template <SpaceLike S>
[[nodiscard]] Mesh<S> make_block(const Block<S>& b) {
  b.validate();
  using Scalar = typename S::Scalar;
  typename Mesh<S>::NodeMatrix x(3, (b.nx + 1) * (b.ny + 1) * (b.nz + 1));
  for (Index k = 0; k <= b.nz; ++k)
    for (Index j = 0; j <= b.ny; ++j)
      for (Index i = 0; i <= b.nx; ++i) {
        const Index n = b.node(i, j, k);
        x(0, n) = b.origin[0] + b.size[0] * Scalar(i) / Scalar(b.nx);
        x(1, n) = b.origin[1] + b.size[1] * Scalar(j) / Scalar(b.ny);
        x(2, n) = b.origin[2] + b.size[2] * Scalar(k) / Scalar(b.nz);
      }
  std::vector<typename Mesh<S>::Cell> cells;
  for (Index k = 0; k < b.nz; ++k)
    for (Index j = 0; j < b.ny; ++j)
      for (Index i = 0; i < b.nx; ++i)
        cells.push_back({b.node(i, j, k), b.node(i + 1, j, k), b.node(i + 1, j + 1, k), b.node(i, j + 1, k),
                         b.node(i, j, k + 1), b.node(i + 1, j, k + 1), b.node(i + 1, j + 1, k + 1), b.node(i, j + 1, k + 1)});
  return Mesh<S>(std::move(x), std::move(cells));
}

}  // namespace sphfem::fem
