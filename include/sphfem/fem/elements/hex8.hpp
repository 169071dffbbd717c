#pragma once
/// \file
/// 3-D hexahedra, total Lagrangian: `Hex8` (trilinear, full 2 x 2 x 2
/// integration; exact for constant strain but it locks in bending, the 3-D plain
/// Q4) and `Hex8Eas` (nine enhanced assumed strain modes, the 3-D counterpart of
/// `Q4Eas`: each normal strain enhanced along its own natural coordinate and each
/// shear strain along the two of its plane). Both take the stress law as a policy:
/// St Venant–Kirchhoff (`SvkLaw`, the default), whose modes `Hex8Eas` condenses
/// exactly, or neo-Hookean (`NeoHookeanLaw`), whose modes it finds by the local
/// Newton iteration of `Q4Eas` (eas.hpp). Strains and stresses in Voigt order
/// `(11, 22, 33, 23, 13, 12)`, engineering shear.

#include <algorithm>
#include <array>
#include <limits>

#include <Eigen/Core>
#include <Eigen/LU>

#include <sphfem/core/space.hpp>
#include <sphfem/fem/element.hpp>
#include <sphfem/fem/elements/eas.hpp>
#include <sphfem/fem/elements/hex.hpp>
#include <sphfem/fem/material.hpp>

namespace sphfem::fem {

/// Hex8: the plain trilinear hexahedron (a model of `Element`, 3-D); `Law` the
/// stress law (`SvkLaw` or `NeoHookeanLaw`, material.hpp).
template <SpaceLike S, class Law = SvkLaw>
struct Hex8 {
  static_assert(S::dim == 3, "sphfem::fem::Hex8 is a 3-D element");
  using Space = S;
  using Scalar = typename S::Scalar;
  using StressLaw = Law;
  static constexpr int nodes = 8;
  static constexpr int dofs = 24;
  using NodeBlock = Eigen::Matrix<Scalar, 3, 8>;
  using Result = ElementResult<Scalar, dofs, nodes>;
  using Elasticity = Eigen::Matrix<Scalar, 6, 6>;
  using Cache = detail::HexGeometry<Scalar>;

  /// Reference geometry of the element with corners `X` (VTK order); `C` and the thickness unused.
  static Cache prepare(const NodeBlock& X, const Elasticity& /*C*/, Scalar /*thickness*/) { return detail::hex_geometry(X); }

  /// Internal force, energy, det F and (when `Tangent`) the material and geometric tangents at nodal displacements `u`.
  /// An inadmissible state of a nonlinear law (det C <= 0 at a Gauss point) gives
  /// zero force and energy and `min_det_F <= 0`: the element counts as inverted.
  template <bool Tangent>
  static void evaluate(const Cache& g, const Elasticity& C, const NodeBlock& u, bool nonlinear, Result& r) {
    r.f.setZero();
    if constexpr (Tangent) {
      r.K.setZero();
      r.G.setZero();
    }
    r.energy = 0;
    r.min_det_F = 1e300;
    Eigen::Matrix<Scalar, 6, 1> E, Sv;
    Eigen::Matrix<Scalar, 3, 3> F;
    Eigen::Matrix<Scalar, 6, 24> B;
    Elasticity Ct;
    for (int q = 0; q < 8; ++q) {
      detail::hex_kinematics(g.dNdX[q], u, nonlinear, E, F, B);
      r.min_det_F = std::min(r.min_det_F, nonlinear ? F.determinant() : Scalar(1));
      if constexpr (Law::linear) {
        Sv.noalias() = C * E;
        r.energy += Scalar(0.5) * g.wJ[q] * E.dot(Sv);
      } else {
        Scalar w = 0;
        if (!Law::evaluate(C, E, Sv, Ct, w)) {
          r.f.setZero();
          if constexpr (Tangent) {
            r.K.setZero();
            r.G.setZero();
          }
          r.energy = 0;
          r.min_det_F = std::min(r.min_det_F, Scalar(0));
          return;
        }
        r.energy += g.wJ[q] * w;
      }
      r.f.noalias() += g.wJ[q] * (B.transpose() * Sv);
      if constexpr (Tangent) {
        if constexpr (Law::linear)
          r.K.noalias() += g.wJ[q] * (B.transpose() * C * B);
        else
          r.K.noalias() += g.wJ[q] * (B.transpose() * Ct * B);
        if (nonlinear) detail::add_hex_geometric_stiffness(g.dNdX[q], Sv, g.wJ[q], r.G);
      }
    }
  }

  /// Second Piola–Kirchhoff stress (Voigt, Pa) at Gauss point `q` (0..7); NaN for
  /// an inadmissible state of a nonlinear law.
  static Eigen::Matrix<Scalar, 6, 1> stress(const Cache& g, const Elasticity& C, const NodeBlock& u, bool nonlinear, int q) {
    Eigen::Matrix<Scalar, 6, 1> E, Sv;
    Eigen::Matrix<Scalar, 3, 3> F;
    Eigen::Matrix<Scalar, 6, 24> B;
    detail::hex_kinematics(g.dNdX[q], u, nonlinear, E, F, B);
    if constexpr (Law::linear) {
      return C * E;
    } else {
      Elasticity Ct;
      Scalar w = 0;
      if (!Law::evaluate(C, E, Sv, Ct, w)) return Sv.setConstant(std::numeric_limits<Scalar>::quiet_NaN());
      return Sv;
    }
  }

  /// Consistent scalar mass matrix for density `rho` (kg/m³).
  static Eigen::Matrix<Scalar, 8, 8> mass(const Cache& g, Scalar rho) { return detail::hex_mass(g, rho); }
  /// Reference volume, m³ (what `area` is for a 2-D element: its measure).
  static Scalar area(const Cache& g) { return g.volume; }
};

/// Hex8Eas: trilinear hexahedron with 9 condensed enhanced strain modes (a model
/// of `Element`, 3-D); `Law` the stress law (`SvkLaw` or `NeoHookeanLaw`).
template <SpaceLike S, class Law = SvkLaw>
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
  using Vec6 = Eigen::Matrix<Scalar, 6, 1>;
  using StressLaw = Law;
  /// Local Newton iterations for the enhanced modes of a nonlinear law (at most).
  static constexpr int mode_iterations = 60;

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
  /// A nonlinear law's inadmissible state (no converged modes) gives zero force and
  /// energy and `min_det_F <= 0`: the element counts as inverted.
  template <bool Tangent>
  static void evaluate(const Cache& c, const Elasticity& C, const NodeBlock& u, bool nonlinear, Result& r) {
    if constexpr (!Law::linear) {
      evaluate_nonlinear<Tangent>(c, C, u, nonlinear, r);
      return;
    }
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

  /// Second Piola–Kirchhoff stress (Voigt, Pa) at Gauss point `q` (0..7), enhanced
  /// strain included; NaN for an inadmissible state of a nonlinear law.
  static Eigen::Matrix<Scalar, 6, 1> stress(const Cache& c, const Elasticity& C, const NodeBlock& u, bool nonlinear, int q) {
    if constexpr (!Law::linear) {
      std::array<Vec6, 8> E, Sq;
      std::array<Eigen::Matrix<Scalar, 6, 24>, 8> B;
      std::array<Elasticity, 8> Cq;
      Modes alpha;
      Eigen::Matrix<Scalar, modes, modes> Kaa;
      Scalar W = 0, min_det = 0;
      if (!solve_modes(c, C, u, nonlinear, E, B, min_det, alpha, Kaa, Sq, Cq, W))
        return Vec6::Constant(std::numeric_limits<Scalar>::quiet_NaN());
      return Sq[static_cast<std::size_t>(q)];
    }
    std::array<Eigen::Matrix<Scalar, 6, 1>, 8> E;
    std::array<Eigen::Matrix<Scalar, 6, 24>, 8> B;
    Eigen::Matrix<Scalar, 3, 3> F;
    Scalar min_det = 1e300;
    const Modes alpha = modes_at(c, u, nonlinear, E, B, F, min_det);
    return C * (E[static_cast<std::size_t>(q)] + c.G[static_cast<std::size_t>(q)] * alpha);
  }

  /// Compatible strains and operators at the Gauss points, then the enhanced modes
  /// of a nonlinear law by the local Newton iteration of `detail::solve_eas_modes`,
  /// with the stresses, tangents and the energy at the solution. Returns false on
  /// an inadmissible state or no convergence: the element counts as inverted.
  static bool solve_modes(const Cache& c, const Elasticity& C, const NodeBlock& u, bool nonlinear, std::array<Vec6, 8>& E,
                          std::array<Eigen::Matrix<Scalar, 6, 24>, 8>& B, Scalar& min_det, Modes& alpha,
                          Eigen::Matrix<Scalar, modes, modes>& Kaa, std::array<Vec6, 8>& Sq, std::array<Elasticity, 8>& Cq,
                          Scalar& W) {
    Eigen::Matrix<Scalar, 3, 3> F;
    min_det = 1e300;
    for (int q = 0; q < 8; ++q) {
      detail::hex_kinematics(c.hex.dNdX[q], u, nonlinear, E[q], F, B[q]);
      min_det = std::min(min_det, nonlinear ? F.determinant() : Scalar(1));
    }
    return detail::solve_eas_modes<Law>(C, E, c.G, c.hex.wJ, c.GtC, c.Kaa_inv, mode_iterations, alpha, Kaa, Sq, Cq, W);
  }

  /// Consistent scalar mass matrix for density `rho` (kg/m³).
  static Eigen::Matrix<Scalar, 8, 8> mass(const Cache& c, Scalar rho) { return detail::hex_mass(c.hex, rho); }
  /// Reference volume, m³.
  static Scalar area(const Cache& c) { return c.hex.volume; }

 private:
  // evaluate() for a nonlinear law: the condensed tangent at the converged modes.
  template <bool Tangent>
  static void evaluate_nonlinear(const Cache& c, const Elasticity& C, const NodeBlock& u, bool nonlinear, Result& r) {
    std::array<Vec6, 8> E, Sq;
    std::array<Eigen::Matrix<Scalar, 6, 24>, 8> B;
    std::array<Elasticity, 8> Cq;
    Modes alpha;
    Eigen::Matrix<Scalar, modes, modes> Kaa;
    Scalar W = 0, min_det = 0;
    if (!solve_modes(c, C, u, nonlinear, E, B, min_det, alpha, Kaa, Sq, Cq, W)) {
      r.f.setZero();
      if constexpr (Tangent) {
        r.K.setZero();
        r.G.setZero();
      }
      r.energy = 0;
      r.min_det_F = std::min(min_det, Scalar(0));  // no admissible state: report as inverted
      return;
    }
    r.min_det_F = min_det;
    r.energy = W;
    const auto geometric = [&](int q, const Vec6& Sv, Scalar w, auto& Gm) {
      detail::add_hex_geometric_stiffness(c.hex.dNdX[q], Sv, w, Gm);
    };
    detail::assemble_eas<Tangent>(B, Sq, Cq, c.G, c.hex.wJ, Kaa, nonlinear, geometric, r);
  }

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
