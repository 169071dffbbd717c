#pragma once
/// \file
/// The lowest eigenpairs of a large sparse `K φ = λ M φ` (K symmetric positive
/// semi-definite, M symmetric positive definite) by subspace iteration with a
/// shift (Bathe & Wilson 1972): each iteration solves `(K − σM) Y = M X` with one
/// sparse LDLᵀ factorisation, then a Rayleigh–Ritz step on the span of Y. The cost
/// is one factorisation and a few hundred sparse solves, against the O(n³) of a
/// dense eigensolver: what a 3-D mesh of thousands of hexahedra needs.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <sphfem/core/error.hpp>

namespace sphfem::fem {

/// Which eigensolver `Structure::natural_frequencies` uses: `automatic` (dense up to
/// `dense_modal_limit` free dofs or when more than 64 modes are asked, else
/// subspace iteration), `dense` (all eigenpairs of the dense matrices; O(n³)) or
/// `subspace` (the lowest k by subspace iteration; sparse).
enum class Eigensolver { automatic, dense, subspace };

/// Free-dof count up to which `Eigensolver::automatic` is dense.
inline constexpr long dense_modal_limit = 1500;

namespace detail {

/// The `k` lowest eigenvalues λ (ascending) of `K φ = λ M φ`, K and M sparse
/// symmetric n × n, by subspace iteration on `min(n, max(2k, k + 8))` vectors until
/// each of the k changes by at most `tol` relatively (10⁻¹⁰ by default) between
/// iterations; with `modes`, the M-orthonormal eigenvectors (n × k). Throws
/// `std::runtime_error` (via `fail`) when the shifted matrix cannot be factorised
/// or after `max_iterations` without convergence.
template <class Scalar, class Fail>
Eigen::Matrix<Scalar, Eigen::Dynamic, 1> subspace_eigen(const Eigen::SparseMatrix<Scalar>& K,
                                                        const Eigen::SparseMatrix<Scalar>& M, long k,
                                                        Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>* modes,
                                                        Fail&& fail, Scalar tol = Scalar(1e-10), int max_iterations = 500) {
  using Dense = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  const long n = K.rows();
  const long p = std::min(n, std::max(2 * k, k + 8));
  // A small negative shift keeps K − σM positive definite should K be only
  // semi-definite (a mechanism); it moves the eigenvalues by 10⁻⁸ of K/M's scale
  // and is taken back out of the result.
  const Scalar sigma = -Scalar(1e-8) * K.diagonal().mean() / M.diagonal().mean();
  Eigen::SparseMatrix<Scalar> A = K - sigma * M;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<Scalar>> ldlt(A);
  if (ldlt.info() != Eigen::Success) fail("the shifted stiffness K - sigma M cannot be factorised");
  // Start: the unit vectors of the dofs with the largest M_ii / K_ii (Bathe's
  // choice: where the low modes live), plus a deterministic pseudo-random spread,
  // so the start is not M-orthogonal to any low mode.
  Dense X = Dense::Zero(n, p);
  std::uint64_t state = 0x9e3779b97f4a7c15ULL;
  for (long i = 0; i < n; ++i)
    for (long j = 0; j < p; ++j) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      X(i, j) = Scalar(static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5);
    }
  {
    Vector ratio(n);
    for (long i = 0; i < n; ++i) ratio[i] = M.coeff(i, i) / std::max(K.coeff(i, i), std::numeric_limits<Scalar>::min());
    for (long j = 1; j < p; ++j) {
      long best = 0;
      ratio.maxCoeff(&best);
      X(best, j) += std::sqrt(Scalar(n));
      ratio[best] = -1;
    }
  }
  Vector lambda = Vector::Constant(p, std::numeric_limits<Scalar>::infinity());
  for (int it = 0; it < max_iterations; ++it) {
    const Dense Y = ldlt.solve(Dense(M * X));
    const Dense Kr = Y.transpose() * (A * Y), Mr = Y.transpose() * (M * Y);
    Eigen::GeneralizedSelfAdjointEigenSolver<Dense> es(Dense(0.5 * (Kr + Kr.transpose())), Dense(0.5 * (Mr + Mr.transpose())));
    if (es.info() != Eigen::Success) fail("the Rayleigh-Ritz eigenproblem failed");
    X = Y * es.eigenvectors();
    const Vector next = es.eigenvalues().array() + sigma;
    bool converged = true;
    for (long i = 0; i < k; ++i)
      converged = converged && std::abs(next[i] - lambda[i]) <= tol * std::max(std::abs(next[i]), std::abs(sigma));
    lambda = next;
    if (converged) {
      if (modes) *modes = X.leftCols(k);
      return lambda.head(k);
    }
  }
  fail("subspace iteration did not converge in " + std::to_string(max_iterations) + " iterations");
  return lambda.head(k);
}

}  // namespace detail
}  // namespace sphfem::fem
