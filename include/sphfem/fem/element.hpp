#pragma once
/// \file
/// The element family: what assembly calls on an element policy. Models live in
/// `elements/` (`Q4`, `Q4Eas`).

#include <concepts>

#include <Eigen/Core>

#include <sphfem/core/space.hpp>

namespace sphfem::fem {

/// What one element evaluation returns: the material tangent `K` and the
/// geometric tangent `G` (per node pair; it acts as `G_ab I` on the dof block),
/// so the full tangent is `K + G ⊗ I`; the internal force `f` (N, dof order
/// `dim * local_node + component`), the strain energy (J) and the smallest
/// `det F` over the quadrature points (<= 0: inverted).
template <class Scalar, int Dofs, int Nodes>
struct ElementResult {
  Eigen::Matrix<Scalar, Dofs, Dofs> K;    ///< material tangent stiffness, N/m
  Eigen::Matrix<Scalar, Nodes, Nodes> G;  ///< geometric (initial-stress) stiffness per node pair, N/m
  Eigen::Matrix<Scalar, Dofs, 1> f;     ///< internal force, N
  Scalar energy = 0;                    ///< strain energy, J
  Scalar min_det_F = 1;                 ///< smallest Jacobian of the deformation
};

/// An element policy: a stateless type with a per-element `Cache` (reference
/// geometry and material constants, precomputed once by `prepare(X, C, thickness)`) and static functions that assembly calls.
/// `evaluate<true>` fills `K`, `G` and `f`; `evaluate<false>` only `f`, energy and det F.
/// `Elasticity` is the material's Voigt matrix (`StVenantKirchhoff::voigt()`: 3 x 3 in 2-D, 6 x 6 in 3-D).
template <class E>
concept Element = requires(const typename E::Cache& c, const typename E::NodeBlock& x,
                           const typename E::Elasticity& C,
                           typename E::Result& r, typename E::Scalar s) {
  { E::nodes } -> std::convertible_to<int>;
  { E::prepare(x, C, s) } -> std::same_as<typename E::Cache>;
  E::template evaluate<true>(c, C, x, true, r);
  { E::mass(c, s) } -> std::same_as<Eigen::Matrix<typename E::Scalar, E::nodes, E::nodes>>;
  { E::area(c) } -> std::same_as<typename E::Scalar>;
};

/// What a structure reads from an element policy beyond the calls of `Element`:
/// `kinds`, how many formulations it holds (a structure's material groups choose
/// among them; `GroupElements` specialises this), and whether formulation `kind`
/// needs a plane-strain material (a law that reads Lamé's λ, μ from the
/// plane-strain C declares `plane_strain_only`).
template <class E>
struct ElementTraits {
  static constexpr int kinds = 1;  ///< formulations held, >= 1
  /// Whether formulation `kind` (0 here) needs `Plane::strain`.
  static constexpr bool plane_strain_only(int /*kind*/) {
    if constexpr (requires { E::plane_strain_only; }) return E::plane_strain_only;
    else return false;
  }
};

}  // namespace sphfem::fem
