#pragma once
// A structure's internal force against the central difference of its energy, and
// its tangent against the central difference of its force, at a displacement u:
// the check that an element (or a stress law) is consistent with its energy.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace sphfem_test {

/// Largest mismatches, relative to the largest force and the largest tangent entry.
struct Consistency {
  double force = 0;    ///< |f − dU/du|
  double tangent = 0;  ///< |K − df/du| over the free dofs
};

/// Central differences of step `h` (m) over every free dof of `st` at `u`.
template <class Structure>
Consistency consistency(const Structure& st, const Eigen::VectorXd& u, double h) {
  using VectorX = Eigen::VectorXd;
  const auto n = st.num_dofs();
  VectorX f;
  double U = 0;
  auto K = st.pattern();
  REQUIRE_FALSE(static_cast<bool>(st.template assemble<true>(u, f, U, &K)));
  const double fscale = f.cwiseAbs().maxCoeff();
  const Eigen::MatrixXd Kd(K);
  const double Kscale = Kd.cwiseAbs().maxCoeff();
  std::vector<bool> fixed(static_cast<std::size_t>(n), false);
  for (const auto d : st.constraints().dofs()) fixed[static_cast<std::size_t>(d)] = true;
  Consistency c;
  Eigen::Index jr = -1;  // reduced index of full dof j (free dofs are numbered in order)
  for (Eigen::Index j = 0; j < n; ++j) {
    if (fixed[static_cast<std::size_t>(j)]) continue;
    ++jr;
    VectorX up = u, um = u, fp, fm;
    up[j] += h;
    um[j] -= h;
    double Up = 0, Um = 0;
    REQUIRE_FALSE(static_cast<bool>(st.template assemble<false>(up, fp, Up, nullptr)));
    REQUIRE_FALSE(static_cast<bool>(st.template assemble<false>(um, fm, Um, nullptr)));
    c.force = std::max(c.force, std::abs((Up - Um) / (2 * h) - f[j]) / fscale);
    const VectorX col = st.restrict(VectorX((fp - fm) / (2 * h)));
    c.tangent = std::max(c.tangent, (col - Kd.col(jr)).cwiseAbs().maxCoeff() / Kscale);
  }
  MESSAGE("largest mismatch: force vs dU/du ", c.force, ", tangent vs df/du ", c.tangent,
          " (relative to the largest entry)");
  return c;
}

}  // namespace sphfem_test
