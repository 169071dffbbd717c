#pragma once
/// \file
/// Bilinear 4-node quad, full 2 x 2 integration, total Lagrangian. Simple and
/// exact for constant strain, but it locks in bending (parasitic shear): use
/// `Q4Eas` for plates and beams.

#include <algorithm>

#include <Eigen/Core>

#include <sphfem/core/space.hpp>
#include <sphfem/fem/element.hpp>
#include <sphfem/fem/elements/quad.hpp>

namespace sphfem::fem {

/// Q4: the plain bilinear quadrilateral (a model of `Element`).
template <SpaceLike S>
struct Q4 {
  static_assert(S::dim == 2, "sphfem::fem::Q4 is a 2-D element");
  using Space = S;
  using Scalar = typename S::Scalar;
  static constexpr int nodes = 4;
  static constexpr int dofs = 8;
  using NodeBlock = Eigen::Matrix<Scalar, 2, 4>;
  using Result = ElementResult<Scalar, dofs, nodes>;
  using Elasticity = Eigen::Matrix<Scalar, 3, 3>;  ///< Voigt elasticity of the material
  using Cache = detail::QuadGeometry<Scalar>;

  /// Reference geometry of the element with corners `X` and thickness `t` (m); `C` unused.
  static Cache prepare(const NodeBlock& X, const Eigen::Matrix<Scalar, 3, 3>& /*C*/, Scalar t) {
    return detail::quad_geometry(X, t);
  }

  /// Internal force, energy, det F and (when `Tangent`) the material and geometric tangents at nodal displacements `u`.
  template <bool Tangent>
  static void evaluate(const Cache& g, const Eigen::Matrix<Scalar, 3, 3>& C, const NodeBlock& u,
                       bool nonlinear, Result& r) {
    r.f.setZero();
    if constexpr (Tangent) {
      r.K.setZero();
      r.G.setZero();
    }
    r.energy = 0;
    r.min_det_F = 1e300;
    Eigen::Matrix<Scalar, 3, 1> E;
    Eigen::Matrix<Scalar, 2, 2> F;
    Eigen::Matrix<Scalar, 3, 8> B;
    for (int q = 0; q < 4; ++q) {
      detail::quad_kinematics(g.dNdX[q], u, nonlinear, E, F, B);
      r.min_det_F = std::min(r.min_det_F, nonlinear ? F.determinant() : Scalar(1));
      const Eigen::Matrix<Scalar, 3, 1> Sv = C * E;
      r.f.noalias() += g.wJt[q] * (B.transpose() * Sv);
      r.energy += Scalar(0.5) * g.wJt[q] * E.dot(Sv);
      if constexpr (Tangent) {
        r.K.noalias() += g.wJt[q] * (B.transpose() * C * B);
        if (nonlinear) detail::add_geometric_stiffness(g.dNdX[q], Sv, g.wJt[q], r.G);
      }
    }
  }

  /// Second Piola–Kirchhoff stress (Voigt `S_11, S_22, S_12`, Pa) at Gauss point `q`.
  static Eigen::Matrix<Scalar, 3, 1> stress(const Cache& g, const Eigen::Matrix<Scalar, 3, 3>& C,
                                            const NodeBlock& u, bool nonlinear, int q) {
    Eigen::Matrix<Scalar, 3, 1> E;
    Eigen::Matrix<Scalar, 2, 2> F;
    Eigen::Matrix<Scalar, 3, 8> B;
    detail::quad_kinematics(g.dNdX[q], u, nonlinear, E, F, B);
    return C * E;
  }

  /// Consistent scalar mass matrix for density x thickness folded in `rho` (kg/m³).
  static Eigen::Matrix<Scalar, 4, 4> mass(const Cache& g, Scalar rho) { return detail::quad_mass(g, rho); }
  /// Reference area, m².
  static Scalar area(const Cache& g) { return g.area; }
};

}  // namespace sphfem::fem
