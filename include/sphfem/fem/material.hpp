#pragma once
/// \file
/// St Venant–Kirchhoff material (linear `S = C : E` between the second
/// Piola–Kirchhoff stress and the Green–Lagrange strain) in plane strain or stress.

#include <Eigen/Core>

#include <sphfem/core/error.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::fem {

/// The 2-D reduction: plane strain (`E_33 = 0`, the default: the plate spans the
/// tank) or plane stress (`S_33 = 0`, thin sheets).
enum class Plane { strain, stress };

/// St Venant–Kirchhoff parameters. `E` Young's modulus (Pa, > 0), `nu` Poisson's
/// ratio (-1 < nu < 0.5), `rho` density (kg/m³, > 0), `thickness` out of plane
/// (m, > 0; 1 = per metre of depth). `validate()` throws `std::invalid_argument`.
template <SpaceLike S>
struct StVenantKirchhoff {
  using Scalar = typename S::Scalar;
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
  /// Elasticity matrix in Voigt form `(E_11, E_22, 2E_12) -> (S_11, S_22, S_12)`, Pa.
  [[nodiscard]] Eigen::Matrix<Scalar, 3, 3> voigt() const {
    Eigen::Matrix<Scalar, 3, 3> C = Eigen::Matrix<Scalar, 3, 3>::Zero();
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

}  // namespace sphfem::fem
