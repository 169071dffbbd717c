#pragma once
/// \file
/// Material parameters (`StVenantKirchhoff`: E, ν, ρ, thickness, plane strain or
/// stress, and its small-strain elasticity `C`) and the stress laws an element
/// evaluates with them: `SvkLaw` (linear `S = C : E` between the second
/// Piola–Kirchhoff stress and the Green–Lagrange strain, the paper's) and
/// `NeoHookeanLaw` (compressible neo-Hookean, in plane strain or in 3-D, which
/// stiffens without bound in compression: for very soft plates).

#include <cmath>

#include <Eigen/Core>
#include <Eigen/LU>

#include <sphfem/core/error.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::fem {

/// The 2-D reduction: plane strain (`E_33 = 0`, the default: the plate spans the
/// tank) or plane stress (`S_33 = 0`, thin sheets).
enum class Plane { strain, stress };

/// St Venant–Kirchhoff parameters. `E` Young's modulus (Pa, > 0), `nu` Poisson's
/// ratio (-1 < nu < 0.5), `rho` density (kg/m³, > 0), `thickness` out of plane
/// (m, > 0; 1 = per metre of depth; 2-D only, with `plane`: a 3-D space ignores
/// both). `validate()` throws `std::invalid_argument`.
template <SpaceLike S>
struct StVenantKirchhoff {
  using Scalar = typename S::Scalar;
  /// Size of the Voigt vectors: 3 in 2-D `(11, 22, 12)`, 6 in 3-D `(11, 22, 33, 23, 13, 12)`.
  static constexpr int voigt_size = S::dim == 2 ? 3 : 6;
  Scalar E = 0;              ///< Young's modulus, Pa
  Scalar nu = 0;             ///< Poisson's ratio
  Scalar rho = 0;            ///< density, kg/m³
  Scalar thickness = 1;      ///< out-of-plane thickness, m
  Plane plane = Plane::strain;  ///< 2-D reduction

  /// Throws `std::invalid_argument` on E <= 0, nu outside (-1, 0.5), rho <= 0, thickness <= 0.
  void validate() const {
    require_positive(E, "fem::StVenantKirchhoff", "E");
    require(nu > Scalar(-1) && nu < Scalar(0.5), "fem::StVenantKirchhoff", "nu", "be in (-1, 0.5)", nu);
    require_positive(rho, "fem::StVenantKirchhoff", "rho");
    require_positive(thickness, "fem::StVenantKirchhoff", "thickness");
  }
  /// Elasticity matrix in Voigt form, engineering shear strains to stresses, Pa:
  /// `(E_11, E_22, 2E_12) -> (S_11, S_22, S_12)` in 2-D (plane strain or stress),
  /// the isotropic 6 x 6 in 3-D.
  [[nodiscard]] Eigen::Matrix<Scalar, voigt_size, voigt_size> voigt() const {
    Eigen::Matrix<Scalar, voigt_size, voigt_size> C = Eigen::Matrix<Scalar, voigt_size, voigt_size>::Zero();
    if constexpr (S::dim == 3) {
      const Scalar lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
      C.template topLeftCorner<3, 3>().setConstant(lambda);
      C.diagonal().template head<3>().array() += 2 * mu;
      C.diagonal().template tail<3>().setConstant(mu);
      return C;
    }
    if (plane == Plane::strain) {
      const Scalar lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
      C << lambda + 2 * mu, lambda, 0, lambda, lambda + 2 * mu, 0, 0, 0, mu;
    } else {
      const Scalar f = E / (1 - nu * nu);
      C << f, f * nu, 0, f * nu, f, 0, 0, 0, f * (1 - nu) / 2;
    }
    return C;
  }
  /// Bending stiffness modulus `E' = E/(1 - nu²)` (plane strain) or `E` (plane stress), Pa.
  [[nodiscard]] Scalar bending_modulus() const { return plane == Plane::strain ? E / (1 - nu * nu) : E; }
};

/// St Venant–Kirchhoff stress law: `S = C E` (Voigt, engineering shear strain).
/// Linear in E, so an element may condense enhanced modes exactly. It softens in
/// compression: past a stretch of 1/√3 the stress falls back towards zero.
struct SvkLaw {
  static constexpr bool linear = true;  ///< S is linear in E
  static constexpr const char* name = "St Venant-Kirchhoff";
  /// Stress `S` (Pa), tangent `Ct = dS/dE` (Pa) and energy density `W` (J/m³) at
  /// Green–Lagrange strain `E` for the small-strain elasticity `C`; returns false
  /// never (the law has no inadmissible strain).
  /// Either Voigt size: 3 (2-D) or 6 (3-D).
  template <class Scalar, int N>
  static bool evaluate(const Eigen::Matrix<Scalar, N, N>& C, const Eigen::Matrix<Scalar, N, 1>& E,
                       Eigen::Matrix<Scalar, N, 1>& S, Eigen::Matrix<Scalar, N, N>& Ct, Scalar& W) {
    S.noalias() = C * E;
    Ct = C;
    W = Scalar(0.5) * E.dot(S);
    return true;
  }
};

/// Compressible neo-Hookean law, in plane strain (C₃₃ = 1, Voigt size 3) or in
/// 3-D (Voigt size 6): `W = μ/2 (tr C − 3) − μ ln J + λ/2 (ln J)²`,
/// `S = μ (I − C⁻¹) + λ ln J C⁻¹`, with `C = I + 2E` and `J = √det C`. Lamé's λ
/// and μ are read from the small-strain elasticity (`C(0,1)` and the last
/// diagonal entry, a shear modulus: the plane-strain or the 3-D C), so the law
/// equals St Venant–Kirchhoff to first order; the pressure grows like λ ln J / J
/// as J → 0, so an element cannot be crushed flat. In 2-D plane strain only (the
/// element refuses plane stress).
struct NeoHookeanLaw {
  static constexpr bool linear = false;  ///< S is nonlinear in E: enhanced modes need a local Newton
  static constexpr const char* name = "neo-Hookean";
  /// As `SvkLaw::evaluate`; returns false when `det C <= 0` (no admissible state:
  /// S, Ct and W are then left unset).
  template <class Scalar>
  static bool evaluate(const Eigen::Matrix<Scalar, 3, 3>& C, const Eigen::Matrix<Scalar, 3, 1>& E,
                       Eigen::Matrix<Scalar, 3, 1>& S, Eigen::Matrix<Scalar, 3, 3>& Ct, Scalar& W) {
    const Scalar lambda = C(0, 1), mu = C(2, 2);
    // det C − 1 and I − C⁻¹ written in E, free of the cancellation of 1 − (1 + ε)
    // at small strain (so the law keeps full relative precision as E → 0).
    const Scalar e12 = E[2] / 2, detE = E[0] * E[1] - e12 * e12;
    const Scalar det_minus_1 = 2 * (E[0] + E[1]) + 4 * detE;
    const Scalar det = 1 + det_minus_1;
    if (!(det > 0)) return false;
    const Scalar lnJ = Scalar(0.5) * std::log1p(det_minus_1);
    Eigen::Matrix<Scalar, 2, 2> Ci;
    Ci << (1 + 2 * E[1]) / det, -E[2] / det, -E[2] / det, (1 + 2 * E[0]) / det;
    const Scalar d00 = (2 * E[0] + 4 * detE) / det, d11 = (2 * E[1] + 4 * detE) / det, d01 = E[2] / det;  // I − C⁻¹
    S << mu * d00 + lambda * lnJ * Ci(0, 0), mu * d11 + lambda * lnJ * Ci(1, 1), mu * d01 + lambda * lnJ * Ci(0, 1);
    W = mu * (E[0] + E[1]) - mu * lnJ + lambda / 2 * lnJ * lnJ;  // μ/2 (tr C − 3) = μ tr E
    static constexpr int I[3] = {0, 1, 0}, J[3] = {0, 1, 1};  // Voigt pairs (0,0), (1,1), (0,1)
    tangent(Ci, lambda, mu - lambda * lnJ, I, J, Ct);
    return true;
  }

  /// The 3-D law (Voigt `(11, 22, 33, 23, 13, 12)`, engineering shear); as the
  /// plane-strain one, returns false when `det C <= 0`.
  template <class Scalar>
  static bool evaluate(const Eigen::Matrix<Scalar, 6, 6>& C, const Eigen::Matrix<Scalar, 6, 1>& E,
                       Eigen::Matrix<Scalar, 6, 1>& S, Eigen::Matrix<Scalar, 6, 6>& Ct, Scalar& W) {
    const Scalar lambda = C(0, 1), mu = C(5, 5);
    Eigen::Matrix<Scalar, 3, 3> e;  // tensor strain
    e << E[0], E[5] / 2, E[4] / 2, E[5] / 2, E[1], E[3] / 2, E[4] / 2, E[3] / 2, E[2];
    // det(I + 2e) − 1 = 2 tr e + 4 (sum of principal 2 x 2 minors) + 8 det e, and
    // I − C⁻¹ = 2 C⁻¹ e: both free of cancellation as e → 0.
    const Scalar minors = e(0, 0) * e(1, 1) - e(0, 1) * e(0, 1) + e(1, 1) * e(2, 2) - e(1, 2) * e(1, 2) +
                          e(0, 0) * e(2, 2) - e(0, 2) * e(0, 2);
    const Scalar det_minus_1 = 2 * e.trace() + 4 * minors + 8 * e.determinant();
    if (!(det_minus_1 > Scalar(-1))) return false;
    const Scalar lnJ = Scalar(0.5) * std::log1p(det_minus_1);
    const Eigen::Matrix<Scalar, 3, 3> Ci = (Eigen::Matrix<Scalar, 3, 3>::Identity() + 2 * e).inverse();
    const Eigen::Matrix<Scalar, 3, 3> D = 2 * Ci * e;  // I − C⁻¹
    static constexpr int I[6] = {0, 1, 2, 1, 0, 0}, J[6] = {0, 1, 2, 2, 2, 1};
    for (int a = 0; a < 6; ++a) S[a] = mu * Scalar(0.5) * (D(I[a], J[a]) + D(J[a], I[a])) + lambda * lnJ * Ci(I[a], J[a]);
    W = mu * e.trace() - mu * lnJ + lambda / 2 * lnJ * lnJ;
    tangent(Ci, lambda, mu - lambda * lnJ, I, J, Ct);
    return true;
  }

 private:
  // dS_ij/dE_kl = λ Ci_ij Ci_kl + m (Ci_ik Ci_jl + Ci_il Ci_jk), m = μ − λ ln J, over
  // the Voigt pairs (I[a], J[a]) of either dimension.
  template <class Scalar, int D, int N>
  static void tangent(const Eigen::Matrix<Scalar, D, D>& Ci, Scalar lambda, Scalar m, const int (&I)[N], const int (&J)[N],
                      Eigen::Matrix<Scalar, N, N>& Ct) {
    for (int a = 0; a < N; ++a)
      for (int b = 0; b < N; ++b) {
        const int i = I[a], j = J[a], k = I[b], l = J[b];
        Ct(a, b) = lambda * Ci(i, j) * Ci(k, l) + m * (Ci(i, k) * Ci(j, l) + Ci(i, l) * Ci(j, k));
      }
  }
};

}  // namespace sphfem::fem
