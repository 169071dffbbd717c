#pragma once
/// \file
/// Trilinear hexahedron kinematics shared by `Hex8` and `Hex8Eas`: 2 x 2 x 2
/// Gauss rule, shape functions, the total Lagrangian strain–displacement operator
/// in 3-D Voigt order `(E_11, E_22, E_33, 2E_23, 2E_13, 2E_12)`.

#include <array>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/LU>

namespace sphfem::fem::detail {

/// Natural coordinates of the 8 corners: the face ζ = -1 counter-clockwise seen
/// from +ζ, from (-1, -1, -1), then the face ζ = +1 in the same order (VTK's).
inline constexpr std::array<std::array<double, 3>, 8> hex_corners{
    {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, {-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}}};

/// Natural coordinates of the 2 x 2 x 2 Gauss points (weights 1): the corners scaled by 1/√3.
inline std::array<std::array<double, 3>, 8> hex_gauss() {
  const double g = 1.0 / std::sqrt(3.0);
  std::array<std::array<double, 3>, 8> p{};
  for (int a = 0; a < 8; ++a)
    for (int k = 0; k < 3; ++k) p[a][k] = g * hex_corners[a][k];
  return p;
}

/// Shape functions at `(xi, eta, zeta)`.
template <class Scalar>
Eigen::Matrix<Scalar, 8, 1> hex_shape(Scalar xi, Scalar eta, Scalar zeta) {
  Eigen::Matrix<Scalar, 8, 1> N;
  for (int a = 0; a < 8; ++a)
    N[a] = Scalar(0.125) * (1 + Scalar(hex_corners[a][0]) * xi) * (1 + Scalar(hex_corners[a][1]) * eta) *
           (1 + Scalar(hex_corners[a][2]) * zeta);
  return N;
}

/// Shape-function derivatives `dN_a/dxi_k` (8 x 3) at `(xi, eta, zeta)`.
template <class Scalar>
Eigen::Matrix<Scalar, 8, 3> hex_shape_derivatives(Scalar xi, Scalar eta, Scalar zeta) {
  Eigen::Matrix<Scalar, 8, 3> d;
  for (int a = 0; a < 8; ++a) {
    const Scalar xa = Scalar(hex_corners[a][0]), ya = Scalar(hex_corners[a][1]), za = Scalar(hex_corners[a][2]);
    d(a, 0) = Scalar(0.125) * xa * (1 + ya * eta) * (1 + za * zeta);
    d(a, 1) = Scalar(0.125) * ya * (1 + xa * xi) * (1 + za * zeta);
    d(a, 2) = Scalar(0.125) * za * (1 + xa * xi) * (1 + ya * eta);
  }
  return d;
}

/// Reference geometry of one hexahedron at its Gauss points: `dN/dX` and `w det J`.
template <class Scalar>
struct HexGeometry {
  std::array<Eigen::Matrix<Scalar, 8, 3>, 8> dNdX;  ///< per Gauss point, 1/m
  std::array<Scalar, 8> wJ{};                         ///< weight x det J, m³
  Scalar volume = 0;                                  ///< element volume, m³
};

/// Precomputes the Gauss-point geometry of the hexahedron with corners `X` (3 x 8).
template <class Scalar>
HexGeometry<Scalar> hex_geometry(const Eigen::Matrix<Scalar, 3, 8>& X) {
  HexGeometry<Scalar> g;
  const auto gp = hex_gauss();
  for (int q = 0; q < 8; ++q) {
    const Eigen::Matrix<Scalar, 8, 3> dN = hex_shape_derivatives(Scalar(gp[q][0]), Scalar(gp[q][1]), Scalar(gp[q][2]));
    const Eigen::Matrix<Scalar, 3, 3> J = X * dN;  // J(i, k) = dX_i / dxi_k
    g.wJ[q] = J.determinant();
    g.dNdX[q] = dN * J.inverse();
    g.volume += g.wJ[q];
  }
  return g;
}

/// Green–Lagrange strain (Voigt, engineering shear), deformation gradient and
/// the operator `B` with `dE = B du` at one point; `nonlinear = false` gives the
/// small-strain forms (`F = I` in `B`).
template <class Scalar>
void hex_kinematics(const Eigen::Matrix<Scalar, 8, 3>& dNdX, const Eigen::Matrix<Scalar, 3, 8>& u, bool nonlinear,
                    Eigen::Matrix<Scalar, 6, 1>& E, Eigen::Matrix<Scalar, 3, 3>& F, Eigen::Matrix<Scalar, 6, 24>& B) {
  const Eigen::Matrix<Scalar, 3, 3> H = u * dNdX;  // H(i, J) = du_i / dX_J
  F = Eigen::Matrix<Scalar, 3, 3>::Identity() + H;
  const Eigen::Matrix<Scalar, 3, 3> Fb = nonlinear ? F : Eigen::Matrix<Scalar, 3, 3>::Identity();
  const Eigen::Matrix<Scalar, 3, 3> G =
      nonlinear ? Eigen::Matrix<Scalar, 3, 3>(Scalar(0.5) * (H + H.transpose() + H.transpose() * H))
                : Eigen::Matrix<Scalar, 3, 3>(Scalar(0.5) * (H + H.transpose()));
  E << G(0, 0), G(1, 1), G(2, 2), 2 * G(1, 2), 2 * G(0, 2), 2 * G(0, 1);
  for (int a = 0; a < 8; ++a)
    for (int i = 0; i < 3; ++i) {
      const int c = 3 * a + i;
      B(0, c) = Fb(i, 0) * dNdX(a, 0);
      B(1, c) = Fb(i, 1) * dNdX(a, 1);
      B(2, c) = Fb(i, 2) * dNdX(a, 2);
      B(3, c) = Fb(i, 1) * dNdX(a, 2) + Fb(i, 2) * dNdX(a, 1);
      B(4, c) = Fb(i, 0) * dNdX(a, 2) + Fb(i, 2) * dNdX(a, 0);
      B(5, c) = Fb(i, 0) * dNdX(a, 1) + Fb(i, 1) * dNdX(a, 0);
    }
}

/// Adds the geometric stiffness `w dN_a . S . dN_b` of one point to the node-pair matrix `G`.
template <class Scalar>
void add_hex_geometric_stiffness(const Eigen::Matrix<Scalar, 8, 3>& dNdX, const Eigen::Matrix<Scalar, 6, 1>& S, Scalar w,
                                 Eigen::Matrix<Scalar, 8, 8>& G) {
  Eigen::Matrix<Scalar, 3, 3> Sm;
  Sm << S[0], S[5], S[4], S[5], S[1], S[3], S[4], S[3], S[2];
  G.noalias() += w * (dNdX * Sm * dNdX.transpose());
}

/// Consistent scalar mass `rho ∫ N_a N_b dV` (8 x 8) of a hexahedron, kg.
template <class Scalar>
Eigen::Matrix<Scalar, 8, 8> hex_mass(const HexGeometry<Scalar>& g, Scalar rho) {
  Eigen::Matrix<Scalar, 8, 8> M = Eigen::Matrix<Scalar, 8, 8>::Zero();
  const auto gp = hex_gauss();
  for (int q = 0; q < 8; ++q) {
    const Eigen::Matrix<Scalar, 8, 1> N = hex_shape(Scalar(gp[q][0]), Scalar(gp[q][1]), Scalar(gp[q][2]));
    M += rho * g.wJ[q] * N * N.transpose();
  }
  return M;
}

}  // namespace sphfem::fem::detail
