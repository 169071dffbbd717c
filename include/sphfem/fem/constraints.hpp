#pragma once
/// \file
/// Dirichlet constraints: prescribed displacement components of nodes.

#include <vector>

#include <sphfem/core/error.hpp>
#include <sphfem/core/space.hpp>

namespace sphfem::fem {

/// A set of prescribed degrees of freedom (dof `dim * node + component`) with
/// their values (m). A dof prescribed twice keeps the last value.
template <SpaceLike S>
class Constraints {
 public:
  using Scalar = typename S::Scalar;
  /// Fixes component `c` (0 = x, 1 = y, ...) of `node` to `value` (m).
  Constraints& fix(Index node, int c, Scalar value = 0) {
    require(node >= 0, "fem::Constraints", "node", "be >= 0", node);
    require(c >= 0 && c < S::dim, "fem::Constraints", "component", "be in [0, dim)", c);
    dofs_.push_back(S::dim * node + c);
    values_.push_back(value);
    return *this;
  }
  /// Fixes every component of `node` to zero (a clamp).
  Constraints& clamp(Index node) {
    for (int c = 0; c < S::dim; ++c) fix(node, c);
    return *this;
  }
  /// Clamps every node in `nodes`.
  Constraints& clamp(const std::vector<Index>& nodes) {
    for (Index n : nodes) clamp(n);
    return *this;
  }
  /// Prescribed dofs, in the order given.
  [[nodiscard]] const std::vector<Index>& dofs() const { return dofs_; }
  /// Prescribed values (m), parallel to `dofs()`.
  [[nodiscard]] const std::vector<Scalar>& values() const { return values_; }
  /// True when nothing is prescribed.
  [[nodiscard]] bool empty() const { return dofs_.empty(); }

 private:
  std::vector<Index> dofs_;
  std::vector<Scalar> values_;
};

}  // namespace sphfem::fem
