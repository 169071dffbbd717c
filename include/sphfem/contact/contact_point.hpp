#pragma once
/// \file
/// What a contact search hands to the contact solve: the target facets (2-D
/// segments, 3-D quadrilateral faces), one candidate contact per particle and the
/// search parameters. A contact spreads its reaction over its facet's nodes by the
/// facet's shape functions at the contact point: `nodes()` and `weights()` give
/// them, two in 2-D (1 − ξ, ξ) and four in 3-D (bilinear), so the solve and the
/// coupling are written once for both dimensions.

#include <algorithm>
#include <array>
#include <type_traits>

#include <sphfem/core/error.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::contact {

/// A target segment (2-D): structure node `a` to node `b`. The boundary runs
/// counter-clockwise, so the outward unit normal of a→b is (t_y, −t_x).
struct Segment {
  Index a = 0;  ///< first node
  Index b = 0;  ///< second node
};

/// A target face (3-D): four structure nodes, ordered so that the normal
/// ∂x/∂ξ × ∂x/∂η of the bilinear map x(ξ, η) = (1−ξ)(1−η) x₀ + ξ(1−η) x₁ + ξη x₂ +
/// (1−ξ)η x₃ on [0, 1]² points out of the structure (`fem::BoundaryFace`).
struct QuadFace {
  std::array<Index, 4> nodes{};  ///< the face's nodes, counter-clockwise seen from outside
};

/// The facet type of dimension `D`: `Segment` (2-D) or `QuadFace` (3-D).
template <int D>
using Facet = std::conditional_t<D == 2, Segment, QuadFace>;

/// One candidate contact between a particle and a segment (or its start vertex), 2-D.
template <SpaceLike S>
struct Contact {
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  static_assert(S::dim == 2, "sphfem::contact::Contact: 2-D segments or 3-D faces");
  /// Nodes that share the reaction.
  static constexpr int facet_nodes = 2;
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
  /// The segment's nodes, A then B.
  [[nodiscard]] std::array<Index, 2> nodes() const { return {node_a, node_b}; }
  /// Each node's share of the reaction: 1 − ξ, ξ.
  [[nodiscard]] std::array<Scalar, 2> weights() const { return {Scalar(1) - xi, xi}; }
};

/// One candidate contact between a particle and a quadrilateral face (its interior,
/// an edge or a corner), 3-D.
template <SpaceLike S>
  requires(S::dim == 3)
struct Contact<S> {
  using Scalar = typename S::Scalar;
  using Vector = typename S::Vector;
  /// Nodes that share the reaction.
  static constexpr int facet_nodes = 4;
  Index particle = 0;               ///< particle index
  Index face = 0;                   ///< face index
  std::array<Index, 4> node{};      ///< the face's nodes (`QuadFace::nodes`)
  Scalar xi = 0;                    ///< ξ ∈ [0, 1] of the closest point on the face
  Scalar eta = 0;                   ///< η ∈ [0, 1] of the closest point on the face
  Vector normal = Vector::Zero();   ///< outward unit normal at the contact (the face's, or radial at an edge or corner)
  Vector point = Vector::Zero();    ///< closest point x_C = x(ξ, η), m
  Scalar gap = 0;                   ///< g = n·(x_p − x_C) − r_c, m; < 0 means penetration
  bool edge = false;                ///< true when the closest point is on the face's edge or corner

  /// In contact now (the solve starts from these): g < 0.
  [[nodiscard]] bool active() const { return gap < Scalar(0); }
  /// The face's nodes.
  [[nodiscard]] const std::array<Index, 4>& nodes() const { return node; }
  /// Each node's share of the reaction: the bilinear shape functions at (ξ, η).
  [[nodiscard]] std::array<Scalar, 4> weights() const {
    const Scalar a = Scalar(1) - xi, b = Scalar(1) - eta;
    return {a * b, xi * b, xi * eta, a * eta};
  }
};

/// The facet value of a nodal field at contact `c`: Σ_k w_k u(node_k), for `u` a
/// full interleaved dof vector (D values per node).
template <SpaceLike S, class VectorX>
[[nodiscard]] typename S::Vector at_contact(const Contact<S>& c, const VectorX& u) {
  if constexpr (S::dim == 2) {
    return (typename S::Scalar(1) - c.xi) * u.template segment<2>(2 * c.node_a) +
           c.xi * u.template segment<2>(2 * c.node_b);
  } else {
    const auto w = c.weights();
    typename S::Vector s = w[0] * u.template segment<S::dim>(S::dim * c.node[0]);
    for (int k = 1; k < 4; ++k) s += w[static_cast<std::size_t>(k)] * u.template segment<S::dim>(S::dim * c.node[static_cast<std::size_t>(k)]);
    return s;
  }
}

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

}  // namespace sphfem::contact
