#pragma once
/// \file
/// Q4 with four enhanced assumed strain modes (EAS-4, the finite-strain form of
/// Simo–Rifai's Q1/E4: the enhanced Green–Lagrange strain is added to the
/// compatible one). The modes are condensed at element level: for St
/// Venant–Kirchhoff (`SvkLaw`, the default) the enhanced equilibrium is linear in
/// the mode amplitudes, so they are solved exactly from the nodal displacements;
/// for a nonlinear law (`NeoHookeanLaw`) by a local Newton iteration started from
/// the linear solution. Either way the element needs no history. Free of shear
/// locking in bending; passes the patch test.

#include <algorithm>
#include <array>
#include <limits>

#include <Eigen/Core>
#include <Eigen/LU>

#include <sphfem/core/space.hpp>
#include <sphfem/fem/element.hpp>
#include <sphfem/fem/elements/eas.hpp>
#include <sphfem/fem/elements/quad.hpp>
#include <sphfem/fem/material.hpp>

namespace sphfem::fem {

/// Q4Eas: bilinear quad with 4 condensed enhanced strain modes (a model of
/// `Element`); `Law` is the stress law (`SvkLaw` or `NeoHookeanLaw`, material.hpp).
template <SpaceLike S, class Law = SvkLaw>
struct Q4Eas {
  static_assert(S::dim == 2, "sphfem::fem::Q4Eas is a 2-D element");
  using Space = S;
  using Scalar = typename S::Scalar;
  static constexpr int nodes = 4;
  static constexpr int dofs = 8;
  using NodeBlock = Eigen::Matrix<Scalar, 2, 4>;
  using Result = ElementResult<Scalar, dofs, nodes>;
  using Elasticity = Eigen::Matrix<Scalar, 3, 3>;  ///< Voigt elasticity of the material
  using Mat3 = Eigen::Matrix<Scalar, 3, 3>;
  using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
  using StressLaw = Law;
  /// The law reads λ, μ from a plane-strain elasticity (Structure checks it).
  static constexpr bool plane_strain_only = !Law::linear;
  /// Local Newton iterations for the enhanced modes of a nonlinear law (at most).
  static constexpr int mode_iterations = 60;

  /// Reference geometry plus the enhanced-strain operators `G_q` (3 x 4 per
  /// Gauss point) and, as they do not depend on the displacement, the weighted
  /// `G_q^T C` and the inverse of the enhanced stiffness `K_aa`.
  struct Cache {
    detail::QuadGeometry<Scalar> quad;               ///< Gauss-point geometry
    std::array<Eigen::Matrix<Scalar, 3, 4>, 4> G;    ///< enhanced strain per mode amplitude
    std::array<Eigen::Matrix<Scalar, 4, 3>, 4> GtC;  ///< w det J t G^T C per Gauss point
    Eigen::Matrix<Scalar, 4, 4> Kaa_inv;             ///< (sum G^T C G w det J t)^-1
  };

  /// Reference geometry of the element with corners `X`, elasticity `C` (Voigt, Pa) and thickness `t` (m).
  static Cache prepare(const NodeBlock& X, const Mat3& C, Scalar t) {
    Cache c;
    c.quad = detail::quad_geometry(X, t);
    const Eigen::Matrix<Scalar, 2, 2> J0 = X * detail::quad_shape_derivatives(Scalar(0), Scalar(0));
    const Scalar j0 = J0.determinant();
    const Eigen::Matrix<Scalar, 2, 2> A = J0.inverse();  // natural -> Cartesian: E = A^T e A
    const auto gp = detail::quad_gauss();
    for (int q = 0; q < 4; ++q) {
      const Scalar xi = Scalar(gp[q][0]), eta = Scalar(gp[q][1]);
      // Natural-coordinate modes (Voigt e_11, e_22, 2e_12): xi, eta in the normal
      // strains and both in the shear; zero mean over the element (patch test).
      Eigen::Matrix<Scalar, 3, 4> Mn;
      Mn << xi, 0, 0, 0, 0, eta, 0, 0, 0, 0, xi, eta;
      for (int m = 0; m < 4; ++m) {
        Eigen::Matrix<Scalar, 2, 2> e;
        e << Mn(0, m), Mn(2, m) / 2, Mn(2, m) / 2, Mn(1, m);
        const Eigen::Matrix<Scalar, 2, 2> Ec = A.transpose() * e * A;
        c.G[q].col(m) << Ec(0, 0), Ec(1, 1), 2 * Ec(0, 1);
        c.G[q].col(m) *= j0 / c.quad.detJ[q];
      }
    }
    Eigen::Matrix<Scalar, 4, 4> Kaa = Eigen::Matrix<Scalar, 4, 4>::Zero();
    for (int q = 0; q < 4; ++q) {
      c.GtC[q] = c.quad.wJt[q] * (c.G[q].transpose() * C);
      Kaa.noalias() += c.GtC[q] * c.G[q];
    }
    c.Kaa_inv = Kaa.inverse();
    return c;
  }

  /// Internal force, energy, det F and (when `Tangent`) the condensed material and the geometric tangents at `u`.
  template <bool Tangent>
  static void evaluate(const Cache& c, const Mat3& C, const NodeBlock& u, bool nonlinear, Result& r) {
    if constexpr (!Law::linear) {
      evaluate_nonlinear<Tangent>(c, C, u, nonlinear, r);
      return;
    }
    const auto& g = c.quad;
    std::array<Eigen::Matrix<Scalar, 3, 1>, 4> E;
    std::array<Eigen::Matrix<Scalar, 3, 8>, 4> B;
    Eigen::Matrix<Scalar, 2, 2> F;
    Eigen::Matrix<Scalar, 4, 1> h = Eigen::Matrix<Scalar, 4, 1>::Zero();
    r.min_det_F = 1e300;
    for (int q = 0; q < 4; ++q) {
      detail::quad_kinematics(g.dNdX[q], u, nonlinear, E[q], F, B[q]);
      r.min_det_F = std::min(r.min_det_F, nonlinear ? F.determinant() : Scalar(1));
      h.noalias() += c.GtC[q] * E[q];
    }
    // Enhanced equilibrium  h + K_aa alpha = 0  (linear in alpha for this material).
    const Eigen::Matrix<Scalar, 4, 4>& Kaa_inv = c.Kaa_inv;
    const Eigen::Matrix<Scalar, 4, 1> alpha = -Kaa_inv * h;
    r.f.setZero();
    r.energy = 0;
    Eigen::Matrix<Scalar, 8, 4> Kua = Eigen::Matrix<Scalar, 8, 4>::Zero();
    if constexpr (Tangent) {
      r.K.setZero();
      r.G.setZero();
    }
    for (int q = 0; q < 4; ++q) {
      const Eigen::Matrix<Scalar, 3, 1> Et = E[q] + c.G[q] * alpha;
      const Eigen::Matrix<Scalar, 3, 1> Sv = C * Et;
      r.f.noalias() += g.wJt[q] * (B[q].transpose() * Sv);
      r.energy += Scalar(0.5) * g.wJt[q] * Et.dot(Sv);
      if constexpr (Tangent) {
        const Eigen::Matrix<Scalar, 8, 3> BtC = g.wJt[q] * (B[q].transpose() * C);
        r.K.noalias() += BtC * B[q];
        Kua.noalias() += B[q].transpose() * c.GtC[q].transpose();
        if (nonlinear) detail::add_geometric_stiffness(g.dNdX[q], Sv, g.wJt[q], r.G);
      }
    }
    if constexpr (Tangent) r.K.noalias() -= Kua * Kaa_inv * Kua.transpose();
  }

  /// Second Piola–Kirchhoff stress (Voigt `S_11, S_22, S_12`, Pa) at Gauss point `q`.
  static Eigen::Matrix<Scalar, 3, 1> stress(const Cache& c, const Mat3& C, const NodeBlock& u,
                                            bool nonlinear, int q) {
    if constexpr (!Law::linear) {
      std::array<Vec3, 4> E;
      std::array<Eigen::Matrix<Scalar, 3, 8>, 4> B;
      Scalar min_det = 0;
      Eigen::Matrix<Scalar, 4, 1> alpha;
      Eigen::Matrix<Scalar, 4, 4> Kaa;
      std::array<Vec3, 4> Sq;
      std::array<Mat3, 4> Cq;
      Scalar W = 0;
      if (!solve_modes(c, C, u, nonlinear, E, B, min_det, alpha, Kaa, Sq, Cq, W))
        return Vec3::Constant(std::numeric_limits<Scalar>::quiet_NaN());
      return Sq[static_cast<std::size_t>(q)];
    }
    const auto& g = c.quad;
    std::array<Eigen::Matrix<Scalar, 3, 1>, 4> E;
    Eigen::Matrix<Scalar, 3, 8> B;
    Eigen::Matrix<Scalar, 2, 2> F;
    Eigen::Matrix<Scalar, 4, 1> h = Eigen::Matrix<Scalar, 4, 1>::Zero();
    for (int p = 0; p < 4; ++p) {
      detail::quad_kinematics(g.dNdX[p], u, nonlinear, E[p], F, B);
      h.noalias() += c.GtC[p] * E[p];
    }
    const Eigen::Matrix<Scalar, 4, 1> alpha = -c.Kaa_inv * h;
    return C * (E[q] + c.G[q] * alpha);
  }

  /// Compatible strains and operators at the Gauss points, then the enhanced
  /// modes `alpha` from `Σ_q w G_qᵀ S(E_q + G_q alpha) = 0` by a damped Newton
  /// iteration from alpha = 0; leaves the stresses, tangents and the energy at the
  /// solution. Returns false on an inadmissible state (det C <= 0 at a Gauss
  /// point, or no convergence): the element counts as inverted.
  static bool solve_modes(const Cache& c, const Mat3& C, const NodeBlock& u, bool nonlinear,
                          std::array<Vec3, 4>& E, std::array<Eigen::Matrix<Scalar, 3, 8>, 4>& B, Scalar& min_det,
                          Eigen::Matrix<Scalar, 4, 1>& alpha, Eigen::Matrix<Scalar, 4, 4>& Kaa,
                          std::array<Vec3, 4>& Sq, std::array<Mat3, 4>& Cq, Scalar& W) {
    const auto& g = c.quad;
    Eigen::Matrix<Scalar, 2, 2> F;
    min_det = 1e300;
    for (int q = 0; q < 4; ++q) {
      detail::quad_kinematics(g.dNdX[q], u, nonlinear, E[q], F, B[q]);
      min_det = std::min(min_det, nonlinear ? F.determinant() : Scalar(1));
    }
    return detail::solve_eas_modes<Law>(C, E, c.G, g.wJt, c.GtC, c.Kaa_inv, mode_iterations, alpha, Kaa, Sq, Cq, W);
  }

  // evaluate() for a nonlinear law: the condensed tangent at the converged modes.
  template <bool Tangent>
  static void evaluate_nonlinear(const Cache& c, const Mat3& C, const NodeBlock& u, bool nonlinear, Result& r) {
    const auto& g = c.quad;
    std::array<Vec3, 4> E, Sq;
    std::array<Eigen::Matrix<Scalar, 3, 8>, 4> B;
    std::array<Mat3, 4> Cq;
    Eigen::Matrix<Scalar, 4, 1> alpha;
    Eigen::Matrix<Scalar, 4, 4> Kaa;
    Scalar W = 0, min_det = 0;
    r.f.setZero();
    if constexpr (Tangent) {
      r.K.setZero();
      r.G.setZero();
    }
    if (!solve_modes(c, C, u, nonlinear, E, B, min_det, alpha, Kaa, Sq, Cq, W)) {
      r.energy = 0;
      r.min_det_F = std::min(min_det, Scalar(0));  // no admissible state: report as inverted
      return;
    }
    r.min_det_F = min_det;
    r.energy = W;
    const auto geometric = [&](int q, const Vec3& Sv, Scalar w, auto& Gm) {
      detail::add_geometric_stiffness(g.dNdX[q], Sv, w, Gm);
    };
    detail::assemble_eas<Tangent>(B, Sq, Cq, c.G, g.wJt, Kaa, nonlinear, geometric, r);
  }

  /// Consistent scalar mass matrix for density `rho` (kg/m³; thickness in the cache).
  static Eigen::Matrix<Scalar, 4, 4> mass(const Cache& c, Scalar rho) { return detail::quad_mass(c.quad, rho); }
  /// Reference area, m².
  static Scalar area(const Cache& c) { return c.quad.area; }
};

}  // namespace sphfem::fem
