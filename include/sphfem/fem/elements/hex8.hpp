#pragma once
/// \file
/// 3-D hexahedra, total Lagrangian, St Venant–Kirchhoff: `Hex8` (trilinear, full
/// 2 x 2 x 2 integration; exact for constant strain but it locks in bending, the
/// 3-D plain Q4) and `Hex8Eas` (nine enhanced assumed strain modes, the 3-D
/// counterpart of `Q4Eas`: each normal strain enhanced along its own natural
/// coordinate and each shear strain along the two of its plane; condensed exactly
/// at element level, as the law is linear in the strain). Strains and stresses in
/// Voigt order `(11, 22, 33, 23, 13, 12)`, engineering shear.

#include <algorithm>
#include <array>

#include <Eigen/Core>
#include <Eigen/LU>

#include <sphfem/core/space.hpp>
#include <sphfem/fem/element.hpp>
#include <sphfem/fem/elements/hex.hpp>

namespace sphfem::fem {

/// Hex8: the plain trilinear hexahedron (a model of `Element`, 3-D).
template <SpaceLike S>
struct Hex8 {
  static_assert(S::dim == 3, "sphfem::fem::Hex8 is a 3-D element");
  using Space = S;
  using Scalar = typename S::Scalar;
  static constexpr int nodes = 8;
  static constexpr int dofs = 24;
  using NodeBlock = Eigen::Matrix<Scalar, 3, 8>;
  using Result = ElementResult<Scalar, dofs, nodes>;
  using Elasticity = Eigen::Matrix<Scalar, 6, 6>;
  using Cache = detail::HexGeometry<Scalar>;

  /// Reference geometry of the element with corners `X` (VTK order); `C` and the thickness unused.
  static Cache prepare(const NodeBlock& X, const Elasticity& /*C*/, Scalar /*thickness*/) { return detail::hex_geometry(X); }

  /// Internal force, energy, det F and (when `Tangent`) the material and geometric tangents at nodal displacements `u`.
  template <bool Tangent>
  static void evaluate(const Cache& g, const Elasticity& C, const NodeBlock& u, bool nonlinear, Result& r) {
    r.f.setZero();
    if constexpr (Tangent) {
      r.K.setZero();
      r.G.setZero();
    }
    r.energy = 0;
    r.min_det_F = 1e300;
    Eigen::Matrix<Scalar, 6, 1> E;
    Eigen::Matrix<Scalar, 3, 3> F;
    Eigen::Matrix<Scalar, 6, 24> B;
    for (int q = 0; q < 8; ++q) {
      detail::hex_kinematics(g.dNdX[q], u, nonlinear, E, F, B);
      r.min_det_F = std::min(r.min_det_F, nonlinear ? F.determinant() : Scalar(1));
      const Eigen::Matrix<Scalar, 6, 1> Sv = C * E;
      r.f.noalias() += g.wJ[q] * (B.transpose() * Sv);
      r.energy += Scalar(0.5) * g.wJ[q] * E.dot(Sv);
      if constexpr (Tangent) {
        r.K.noalias() += g.wJ[q] * (B.transpose() * C * B);
        if (nonlinear) detail::add_hex_geometric_stiffness(g.dNdX[q], Sv, g.wJ[q], r.G);
      }
    }
  }

  /// Second Piola–Kirchhoff stress (Voigt, Pa) at Gauss point `q` (0..7).
  static Eigen::Matrix<Scalar, 6, 1> stress(const Cache& g, const Elasticity& C, const NodeBlock& u, bool nonlinear, int q) {
    Eigen::Matrix<Scalar, 6, 1> E;
    Eigen::Matrix<Scalar, 3, 3> F;
    Eigen::Matrix<Scalar, 6, 24> B;
    detail::hex_kinematics(g.dNdX[q], u, nonlinear, E, F, B);
    return C * E;
  }

  /// Consistent scalar mass matrix for density `rho` (kg/m³).
  static Eigen::Matrix<Scalar, 8, 8> mass(const Cache& g, Scalar rho) { return detail::hex_mass(g, rho); }
  /// Reference volume, m³ (what `area` is for a 2-D element: its measure).
  static Scalar area(const Cache& g) { return g.volume; }
};

/// Hex8Eas: trilinear hexahedron with 9 condensed enhanced strain modes (a model of `Element`, 3-D).
template <SpaceLike S>
struct Hex8Eas {
  static_assert(S::dim == 3, "sphfem::fem::Hex8Eas is a 3-D element");
  using Space = S;
  using Scalar = typename S::Scalar;
  static constexpr int nodes = 8;
  static constexpr int dofs = 24;
  static constexpr int modes = 9;
  using NodeBlock = Eigen::Matrix<Scalar, 3, 8>;
  using Result = ElementResult<Scalar, dofs, nodes>;
  using Elasticity = Eigen::Matrix<Scalar, 6, 6>;
  using Modes = Eigen::Matrix<Scalar, modes, 1>;

  /// Reference geometry plus the enhanced-strain operators `G_q` (6 x 9 per Gauss
  /// point), the weighted `G_qᵀ C` and the inverse of the enhanced stiffness `K_aa`.
  struct Cache {
    detail::HexGeometry<Scalar> hex;                     ///< Gauss-point geometry
    std::array<Eigen::Matrix<Scalar, 6, modes>, 8> G;    ///< enhanced strain per mode amplitude
    std::array<Eigen::Matrix<Scalar, modes, 6>, 8> GtC;  ///< w det J G^T C per Gauss point
    Eigen::Matrix<Scalar, modes, modes> Kaa_inv;         ///< (sum G^T C G w det J)^-1
  };

  /// Reference geometry of the element with corners `X` (VTK order) and elasticity `C` (Voigt, Pa); thickness unused.
  static Cache prepare(const NodeBlock& X, const Elasticity& C, Scalar /*thickness*/) {
    Cache c;
    c.hex = detail::hex_geometry(X);
    const Eigen::Matrix<Scalar, 3, 3> J0 = X * detail::hex_shape_derivatives(Scalar(0), Scalar(0), Scalar(0));
    const Scalar j0 = J0.determinant();
    const Eigen::Matrix<Scalar, 3, 3> A = J0.inverse();  // natural -> Cartesian: E = A^T e A
    const auto gp = detail::hex_gauss();
    for (int q = 0; q < 8; ++q) {
      const Scalar xi = Scalar(gp[q][0]), eta = Scalar(gp[q][1]), zeta = Scalar(gp[q][2]);
      for (int m = 0; m < modes; ++m) {
        // Natural-coordinate modes, zero mean over the element (patch test):
        // e_11 ~ xi, e_22 ~ eta, e_33 ~ zeta; 2e_12 ~ xi, eta; 2e_23 ~ eta, zeta; 2e_13 ~ xi, zeta.
        Eigen::Matrix<Scalar, 3, 3> e = Eigen::Matrix<Scalar, 3, 3>::Zero();
        auto shear = [&](int i, int j, Scalar v) { e(i, j) = e(j, i) = v / 2; };
        switch (m) {
          case 0: e(0, 0) = xi; break;
          case 1: e(1, 1) = eta; break;
          case 2: e(2, 2) = zeta; break;
          case 3: shear(0, 1, xi); break;
          case 4: shear(0, 1, eta); break;
          case 5: shear(1, 2, eta); break;
          case 6: shear(1, 2, zeta); break;
          case 7: shear(0, 2, xi); break;
          default: shear(0, 2, zeta); break;
        }
        const Eigen::Matrix<Scalar, 3, 3> Ec = A.transpose() * e * A;
        c.G[q].col(m) << Ec(0, 0), Ec(1, 1), Ec(2, 2), 2 * Ec(1, 2), 2 * Ec(0, 2), 2 * Ec(0, 1);
        c.G[q].col(m) *= j0 / c.hex.wJ[q];
      }
    }
    Eigen::Matrix<Scalar, modes, modes> Kaa = Eigen::Matrix<Scalar, modes, modes>::Zero();
    for (int q = 0; q < 8; ++q) {
      c.GtC[q] = c.hex.wJ[q] * (c.G[q].transpose() * C);
      Kaa.noalias() += c.GtC[q] * c.G[q];
    }
    c.Kaa_inv = Kaa.inverse();
    return c;
  }

  /// Internal force, energy, det F and (when `Tangent`) the condensed material and the geometric tangents at `u`.
  template <bool Tangent>
  static void evaluate(const Cache& c, const Elasticity& C, const NodeBlock& u, bool nonlinear, Result& r) {
    const auto& g = c.hex;
    std::array<Eigen::Matrix<Scalar, 6, 1>, 8> E;
    std::array<Eigen::Matrix<Scalar, 6, 24>, 8> B;
    Eigen::Matrix<Scalar, 3, 3> F;
    r.min_det_F = 1e300;
    const Modes alpha = modes_at(c, u, nonlinear, E, B, F, r.min_det_F);
    r.f.setZero();
    r.energy = 0;
    Eigen::Matrix<Scalar, 24, modes> Kua = Eigen::Matrix<Scalar, 24, modes>::Zero();
    if constexpr (Tangent) {
      r.K.setZero();
      r.G.setZero();
    }
    for (int q = 0; q < 8; ++q) {
      const Eigen::Matrix<Scalar, 6, 1> Et = E[q] + c.G[q] * alpha;
      const Eigen::Matrix<Scalar, 6, 1> Sv = C * Et;
      r.f.noalias() += g.wJ[q] * (B[q].transpose() * Sv);
      r.energy += Scalar(0.5) * g.wJ[q] * Et.dot(Sv);
      if constexpr (Tangent) {
        r.K.noalias() += g.wJ[q] * (B[q].transpose() * C * B[q]);
        Kua.noalias() += B[q].transpose() * c.GtC[q].transpose();
        if (nonlinear) detail::add_hex_geometric_stiffness(g.dNdX[q], Sv, g.wJ[q], r.G);
      }
    }
    if constexpr (Tangent) r.K.noalias() -= Kua * c.Kaa_inv * Kua.transpose();
  }

  /// Second Piola–Kirchhoff stress (Voigt, Pa) at Gauss point `q` (0..7), enhanced strain included.
  static Eigen::Matrix<Scalar, 6, 1> stress(const Cache& c, const Elasticity& C, const NodeBlock& u, bool nonlinear, int q) {
    std::array<Eigen::Matrix<Scalar, 6, 1>, 8> E;
    std::array<Eigen::Matrix<Scalar, 6, 24>, 8> B;
    Eigen::Matrix<Scalar, 3, 3> F;
    Scalar min_det = 1e300;
    const Modes alpha = modes_at(c, u, nonlinear, E, B, F, min_det);
    return C * (E[static_cast<std::size_t>(q)] + c.G[static_cast<std::size_t>(q)] * alpha);
  }

  /// Consistent scalar mass matrix for density `rho` (kg/m³).
  static Eigen::Matrix<Scalar, 8, 8> mass(const Cache& c, Scalar rho) { return detail::hex_mass(c.hex, rho); }
  /// Reference volume, m³.
  static Scalar area(const Cache& c) { return c.hex.volume; }

 private:
  // Compatible strains and operators at the Gauss points, and the mode amplitudes
  // from the enhanced equilibrium `h + K_aa alpha = 0` (linear for this law).
  static Modes modes_at(const Cache& c, const NodeBlock& u, bool nonlinear, std::array<Eigen::Matrix<Scalar, 6, 1>, 8>& E,
                        std::array<Eigen::Matrix<Scalar, 6, 24>, 8>& B, Eigen::Matrix<Scalar, 3, 3>& F, Scalar& min_det) {
    Modes h = Modes::Zero();
    for (int q = 0; q < 8; ++q) {
      detail::hex_kinematics(c.hex.dNdX[q], u, nonlinear, E[q], F, B[q]);
      min_det = std::min(min_det, nonlinear ? F.determinant() : Scalar(1));
      h.noalias() += c.GtC[q] * E[q];
    }
    return -c.Kaa_inv * h;
  }
};

}  // namespace sphfem::fem
