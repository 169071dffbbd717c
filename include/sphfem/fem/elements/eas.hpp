#pragma once
/// \file
/// The enhanced-strain condensation of a nonlinear stress law, shared by `Q4Eas`
/// and `Hex8Eas`: the mode amplitudes from the element's enhanced equilibrium by a
/// local Newton iteration, then the internal force and the condensed tangent at
/// them. Written once over the Gauss-point count `NQ`, the Voigt size `NV`, the
/// mode count `NM` and the element's dof count `ND`, so the 2-D and the 3-D
/// element run the same iteration.

#include <array>
#include <cstddef>
#include <limits>

#include <Eigen/Core>
#include <Eigen/LU>

namespace sphfem::fem::detail {

/// Enhanced modes `alpha` of a nonlinear `Law` from `Σ_q w_q G_qᵀ S(E_q + G_q alpha) = 0`,
/// given the compatible strains `E` and the operators `G` at the `NQ` Gauss points
/// (weights `w`: weight × det J, × thickness in 2-D), the small-strain `GtC`
/// (`w G_qᵀ C`) and `Kaa_inv` (its enhanced stiffness, inverted) for the start.
/// A damped Newton iteration of at most `max_iterations`, each step halved until
/// it is admissible and lowers the element energy (Armijo) or the residual. Leaves
/// the stresses `Sq`, tangents `Cq`, the enhanced Hessian `Kaa` and the energy `W`
/// (J) at the solution. Returns false on an inadmissible state (det C <= 0 at a
/// Gauss point) or no convergence: the element then counts as inverted.
template <class Law, class Scalar, std::size_t NQ, int NV, int NM>
bool solve_eas_modes(const Eigen::Matrix<Scalar, NV, NV>& C, const std::array<Eigen::Matrix<Scalar, NV, 1>, NQ>& E,
                     const std::array<Eigen::Matrix<Scalar, NV, NM>, NQ>& G, const std::array<Scalar, NQ>& w,
                     const std::array<Eigen::Matrix<Scalar, NM, NV>, NQ>& GtC, const Eigen::Matrix<Scalar, NM, NM>& Kaa_inv,
                     int max_iterations, Eigen::Matrix<Scalar, NM, 1>& alpha, Eigen::Matrix<Scalar, NM, NM>& Kaa,
                     std::array<Eigen::Matrix<Scalar, NV, 1>, NQ>& Sq, std::array<Eigen::Matrix<Scalar, NV, NV>, NQ>& Cq,
                     Scalar& W) {
  using Modes = Eigen::Matrix<Scalar, NM, 1>;
  using Strain = Eigen::Matrix<Scalar, NV, 1>;
  // alpha = 0 is the compatible strain (C = FᵀF, admissible whenever det F > 0);
  // a Newton correction that leaves the law's admissible set is halved.
  Scalar scale = 0;  // size of the stress terms, for the convergence test
  auto at = [&](const Modes& a, Modes& res) {
    res.setZero();
    Kaa.setZero();
    W = 0;
    scale = 0;
    for (std::size_t q = 0; q < NQ; ++q) {
      const Strain Et = E[q] + G[q] * a;
      Scalar wq = 0;
      if (!Law::evaluate(C, Et, Sq[q], Cq[q], wq)) return false;
      W += w[q] * wq;
      const Eigen::Matrix<Scalar, NM, NV> GtW = w[q] * G[q].transpose();
      res.noalias() += GtW * Sq[q];
      Kaa.noalias() += GtW * Cq[q] * G[q];
      scale += (GtW * Sq[q]).cwiseAbs().sum();
    }
    return true;
  };
  // The small-strain solution is the better start when it is admissible and lower
  // in energy (it is exact at small strain); else alpha = 0. alpha = 0 is
  // evaluated first (it decides admissibility), the small-strain solution last, so
  // the usual choice leaves its state in place and needs no third evaluation.
  Modes res, h = Modes::Zero();
  alpha.setZero();
  if (!at(alpha, res)) return false;
  const Scalar W_zero = W;
  for (std::size_t q = 0; q < NQ; ++q) h.noalias() += GtC[q] * E[q];
  const Modes linear = -Kaa_inv * h;
  Modes res_linear;
  if (at(linear, res_linear) && W < W_zero) {
    alpha = linear;
    res = res_linear;
  } else {
    (void)at(alpha, res);  // back to alpha = 0's state
  }
  for (int it = 0; it < max_iterations; ++it) {
    if (res.norm() <= Scalar(1e-10) * scale + std::numeric_limits<Scalar>::min()) return true;
    const Modes d = Kaa.partialPivLu().solve(res);
    if (!d.allFinite()) return false;
    // alpha minimises the element energy W(alpha) (res = dW/dalpha, Kaa its
    // positive definite Hessian for a polyconvex law): backtrack until the step is
    // admissible and decreases W enough (Armijo) or the residual, so it cannot cycle.
    const Scalar W0 = W, slope = res.dot(d);
    Scalar step = 1;
    bool moved = false;
    for (int cut = 0; cut < 30 && !moved; ++cut, step /= 2) {
      const Modes trial = alpha - step * d;
      Modes rt;
      if (at(trial, rt) && (W <= W0 - Scalar(1e-4) * step * slope || rt.norm() < res.norm())) {
        alpha = trial;
        res = rt;
        moved = true;
      }
    }
    if (!moved) break;  // at the round-off floor: nothing lowers energy or residual
  }
  return res.norm() <= Scalar(1e-6) * scale;
}

/// Internal force `r.f` and (when `Tangent`) the condensed material tangent
/// `K − K_ua K_aa⁻¹ K_au` and the geometric node-pair matrix `r.G` at converged
/// modes: `B` the compatible operators, `Sq`, `Cq` the stresses and tangents at the
/// Gauss points, `Kaa` the enhanced Hessian there; `add_geometric(q, S, w, G)`
/// adds one point's geometric stiffness (called only when `nonlinear`). `r.f`,
/// `r.K` and `r.G` are overwritten.
template <bool Tangent, class Result, class Scalar, std::size_t NQ, int NV, int NM, int ND, class AddGeometric>
void assemble_eas(const std::array<Eigen::Matrix<Scalar, NV, ND>, NQ>& B, const std::array<Eigen::Matrix<Scalar, NV, 1>, NQ>& Sq,
                  const std::array<Eigen::Matrix<Scalar, NV, NV>, NQ>& Cq, const std::array<Eigen::Matrix<Scalar, NV, NM>, NQ>& G,
                  const std::array<Scalar, NQ>& w, const Eigen::Matrix<Scalar, NM, NM>& Kaa, bool nonlinear,
                  AddGeometric&& add_geometric, Result& r) {
  r.f.setZero();
  if constexpr (Tangent) {
    r.K.setZero();
    r.G.setZero();
  }
  Eigen::Matrix<Scalar, ND, NM> Kua = Eigen::Matrix<Scalar, ND, NM>::Zero();
  for (std::size_t q = 0; q < NQ; ++q) {
    r.f.noalias() += w[q] * (B[q].transpose() * Sq[q]);
    if constexpr (Tangent) {
      const Eigen::Matrix<Scalar, ND, NV> BtC = w[q] * (B[q].transpose() * Cq[q]);
      r.K.noalias() += BtC * B[q];
      Kua.noalias() += BtC * G[q];
      if (nonlinear) add_geometric(static_cast<int>(q), Sq[q], w[q], r.G);
    }
  }
  if constexpr (Tangent) r.K.noalias() -= Kua * Kaa.partialPivLu().solve(Kua.transpose());
}

}  // namespace sphfem::fem::detail
