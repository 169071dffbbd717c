#pragma once
/// \file
/// Bilinear quadrilateral kinematics shared by `Q4` and `Q4Eas`: 2 x 2 Gauss
/// rule, shape functions, the total Lagrangian strain–displacement operator.

#include <array>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/LU>

#include <sphfem/core/space.hpp>

namespace sphfem::fem::detail {

/// Natural coordinates of the 4 corners, counter-clockwise from (-1, -1).
inline constexpr std::array<std::array<double, 2>, 4> quad_corners{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}};

/// Natural coordinates of the 2 x 2 Gauss points (weights 1).
inline std::array<std::array<double, 2>, 4> quad_gauss() {
  const double g = 1.0 / std::sqrt(3.0);
  return {{{-g, -g}, {g, -g}, {g, g}, {-g, g}}};
}

/// Shape functions at `(xi, eta)`.
template <class Scalar>
Eigen::Matrix<Scalar, 4, 1> quad_shape(Scalar xi, Scalar eta) {
  Eigen::Matrix<Scalar, 4, 1> N;
  for (int a = 0; a < 4; ++a)
    N[a] = Scalar(0.25) * (1 + Scalar(quad_corners[a][0]) * xi) * (1 + Scalar(quad_corners[a][1]) * eta);
  return N;
}

/// Shape-function derivatives `dN_a/dxi_k` (4 x 2) at `(xi, eta)`.
template <class Scalar>
Eigen::Matrix<Scalar, 4, 2> quad_shape_derivatives(Scalar xi, Scalar eta) {
  Eigen::Matrix<Scalar, 4, 2> d;
  for (int a = 0; a < 4; ++a) {
    const Scalar xa = Scalar(quad_corners[a][0]), ya = Scalar(quad_corners[a][1]);
    d(a, 0) = Scalar(0.25) * xa * (1 + ya * eta);
    d(a, 1) = Scalar(0.25) * ya * (1 + xa * xi);
  }
  return d;
}

/// Reference geometry of one quad at its Gauss points: `dN/dX` and `w det J t`.
template <class Scalar>
struct QuadGeometry {
  std::array<Eigen::Matrix<Scalar, 4, 2>, 4> dNdX;  ///< per Gauss point, 1/m
  std::array<Scalar, 4> wJt{};                        ///< weight x det J x thickness, m³
  std::array<Scalar, 4> detJ{};                       ///< det J at the Gauss points, m²
  Scalar area = 0;                                    ///< element area, m²
  Scalar thickness = 1;                               ///< m
};

/// Precomputes the Gauss-point geometry of the quad with corners `X` (2 x 4).
template <class Scalar>
QuadGeometry<Scalar> quad_geometry(const Eigen::Matrix<Scalar, 2, 4>& X, Scalar thickness) {
  QuadGeometry<Scalar> g;
  g.thickness = thickness;
  const auto gp = quad_gauss();
  for (int q = 0; q < 4; ++q) {
    const Eigen::Matrix<Scalar, 4, 2> dN = quad_shape_derivatives(Scalar(gp[q][0]), Scalar(gp[q][1]));
    const Eigen::Matrix<Scalar, 2, 2> J = X * dN;  // J(i, k) = dX_i / dxi_k
    g.detJ[q] = J.determinant();
    g.dNdX[q] = dN * J.inverse();
    g.wJt[q] = g.detJ[q] * thickness;
    g.area += g.detJ[q];
  }
  return g;
}

/// Green–Lagrange strain (Voigt, engineering shear), deformation gradient and
/// the operator `B` with `dE = B du` at one point; `nonlinear = false` gives the
/// small-strain forms (`F = I` in `B`).
template <class Scalar>
void quad_kinematics(const Eigen::Matrix<Scalar, 4, 2>& dNdX, const Eigen::Matrix<Scalar, 2, 4>& u,
                     bool nonlinear, Eigen::Matrix<Scalar, 3, 1>& E, Eigen::Matrix<Scalar, 2, 2>& F,
                     Eigen::Matrix<Scalar, 3, 8>& B) {
  const Eigen::Matrix<Scalar, 2, 2> H = u * dNdX;  // H(i, J) = du_i / dX_J
  F = Eigen::Matrix<Scalar, 2, 2>::Identity() + H;
  const Eigen::Matrix<Scalar, 2, 2> Fb = nonlinear ? F : Eigen::Matrix<Scalar, 2, 2>::Identity();
  if (nonlinear) {
    const Eigen::Matrix<Scalar, 2, 2> G = Scalar(0.5) * (H + H.transpose() + H.transpose() * H);
    E << G(0, 0), G(1, 1), 2 * G(0, 1);
  } else {
    E << H(0, 0), H(1, 1), H(0, 1) + H(1, 0);
  }
  for (int a = 0; a < 4; ++a)
    for (int i = 0; i < 2; ++i) {
      B(0, 2 * a + i) = Fb(i, 0) * dNdX(a, 0);
      B(1, 2 * a + i) = Fb(i, 1) * dNdX(a, 1);
      B(2, 2 * a + i) = Fb(i, 0) * dNdX(a, 1) + Fb(i, 1) * dNdX(a, 0);
    }
}

/// Adds the geometric stiffness `w dN_a . S . dN_b` of one point to the node-pair matrix `G`.
template <class Scalar>
void add_geometric_stiffness(const Eigen::Matrix<Scalar, 4, 2>& dNdX, const Eigen::Matrix<Scalar, 3, 1>& S,
                             Scalar w, Eigen::Matrix<Scalar, 4, 4>& G) {
  Eigen::Matrix<Scalar, 2, 2> Sm;
  Sm << S[0], S[2], S[2], S[1];
  G.noalias() += w * (dNdX * Sm * dNdX.transpose());
}

/// Consistent scalar mass `rho t ∫ N_a N_b dA` (4 x 4) of a quad, kg.
template <class Scalar>
Eigen::Matrix<Scalar, 4, 4> quad_mass(const QuadGeometry<Scalar>& g, Scalar rho) {
  Eigen::Matrix<Scalar, 4, 4> M = Eigen::Matrix<Scalar, 4, 4>::Zero();
  const auto gp = quad_gauss();
  for (int q = 0; q < 4; ++q) {
    const Eigen::Matrix<Scalar, 4, 1> N = quad_shape(Scalar(gp[q][0]), Scalar(gp[q][1]));
    M += rho * g.wJt[q] * N * N.transpose();
  }
  return M;
}

}  // namespace sphfem::fem::detail
