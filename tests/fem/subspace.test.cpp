// The sparse modal analysis (fem/subspace.hpp, issue 20 item 4): subspace
// iteration gives the dense eigensolver's lowest frequencies and modes; and on a
// mesh too large for the dense solver, a clamped strip's first bending and torsion
// frequencies against Euler-Bernoulli and St Venant torsion within 1 %. The clamp
// also stops the section warping at the root, which stiffens the strip in torsion
// by about 1 % × (1 m / L) (measured, docs/3d.md): hence L = 20 b.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include <sphfem/fem.hpp>
#include <sphfem/fem/elements/hex8.hpp>

using S = sphfem::Space3d;
using V = S::Vector;
using sphfem::Index;
namespace fem = sphfem::fem;
using VectorX = Eigen::VectorXd;
using MatrixX = Eigen::MatrixXd;
using Eas = fem::Hex8Eas<S>;
using Material = fem::StVenantKirchhoff<S>;

namespace {

// Largest relative difference of the k lowest frequencies, subspace against dense,
// and the largest residual |K φ − ω² M φ| / |K φ| of the subspace modes.
struct Agreement {
  double frequency = 0, residual = 0, orthonormal = 0;
};

Agreement compare(const fem::Structure<S, Eas>& st, Index k) {
  MatrixX modes;
  const VectorX dense = st.natural_frequencies(k, nullptr, fem::Eigensolver::dense);
  const VectorX sub = st.natural_frequencies(k, &modes, fem::Eigensolver::subspace);
  Agreement a;
  for (Index i = 0; i < k; ++i) {
    a.frequency = std::max(a.frequency, std::abs(sub[i] / dense[i] - 1));
    const VectorX Kp = st.initial_stiffness() * modes.col(i), Mp = st.mass() * modes.col(i);
    a.residual = std::max(a.residual, (Kp - sub[i] * sub[i] * Mp).norm() / Kp.norm());
  }
  a.orthonormal = (modes.transpose() * st.mass() * modes - MatrixX::Identity(k, k)).cwiseAbs().maxCoeff();
  return a;
}

}  // namespace

TEST_CASE("Subspace iteration gives the dense eigensolver's lowest frequencies and modes") {
  const fem::Block<S> blk{.size = V(1, 0.1, 0.05), .nx = 12, .ny = 2, .nz = 2};
  const Material mat{.E = 1e7, .nu = 0.3, .rho = 1000};
  fem::Constraints<S> clamp;
  clamp.clamp(blk.face_nodes(fem::Face::x_lo));
  const fem::Structure<S, Eas> clamped(fem::make_block(blk), mat, clamp, {.nonlinear = false});
  const Agreement c = compare(clamped, 8);
  MESSAGE("clamped, 8 modes: frequencies within ", c.frequency, ", residual ", c.residual, ", M-orthonormal to ",
          c.orthonormal);
  CHECK(c.frequency < 1e-9);
  CHECK(c.residual < 1e-6);
  CHECK(c.orthonormal < 1e-9);

}

TEST_CASE("A clamped strip's first bending and torsion frequencies within 1 % of Euler-Bernoulli and St Venant "
          "(9 180 dofs, subspace iteration)") {
  // L = 2 m, b = 0.1 m, t = 0.05 m, nu = 0; 20 x 16 x 8 Hex8Eas (the torsion mode
  // needs the section resolved: 4 x 2 elements across give +5 %).
  const double L = 2, b = 0.1, t = 0.05, E = 1e7, rho = 1000;
  const fem::Block<S> blk{.origin = V(0, -b / 2, -t / 2), .size = V(L, b, t), .nx = 20, .ny = 16, .nz = 8};
  fem::Constraints<S> c;
  c.clamp(blk.face_nodes(fem::Face::x_lo));
  const fem::Structure<S, Eas> st(fem::make_block(blk), Material{.E = E, .nu = 0, .rho = rho}, c, {.nonlinear = false});
  REQUIRE(st.num_free() > fem::dense_modal_limit);  // the automatic choice is the subspace iteration
  MatrixX modes;
  const VectorX w = st.natural_frequencies(8, &modes);
  // Euler-Bernoulli, bending about the weak axis: beta_1² sqrt(EI / (rho A L⁴)).
  const double I = b * t * t * t / 12, A = b * t, beta = 1.875104068711961;
  const double bending = beta * beta * std::sqrt(E * I / (rho * A * L * L * L * L));
  // St Venant torsion, clamped-free: (pi / 2L) sqrt(G J / (rho I_p)), J = k b t³ with
  // k = (1 − 192/π⁵ (t/b) Σ_odd tanh(nπb/2t)/n⁵) / 3, I_p = b t (b² + t²) / 12.
  double sum = 0;
  for (int n = 1; n < 100; n += 2) sum += std::tanh(n * std::numbers::pi * b / (2 * t)) / std::pow(n, 5);
  const double J = (1 - 192 / std::pow(std::numbers::pi, 5) * (t / b) * sum) / 3 * b * t * t * t;
  const double Ip = b * t * (b * b + t * t) / 12, torsion = std::numbers::pi / (2 * L) * std::sqrt(E / 2 * J / (rho * Ip));
  // The torsion mode: the one whose tip turns most (the difference of u_z across the width).
  const Index left = blk.node(blk.nx, 0, blk.nz / 2), right = blk.node(blk.nx, blk.ny, blk.nz / 2);
  Index which = -1;
  double most = 0;
  for (Index m = 0; m < w.size(); ++m) {
    const VectorX u = st.expand(VectorX(modes.col(m)), VectorX::Zero(st.num_dofs()));
    const double twist = std::abs(u[3 * right + 2] - u[3 * left + 2]) / b, lift = std::abs(u[3 * right + 2] + u[3 * left + 2]) / 2;
    if (twist > most && twist > 10 * lift) most = twist, which = m;
  }
  REQUIRE(which >= 0);
  MESSAGE("first bending ", w[0], " rad/s, Euler-Bernoulli ", bending, " (", (w[0] / bending - 1) * 100, " %); torsion (mode ",
          which + 1, ") ", w[which], " rad/s, St Venant ", torsion, " (", (w[which] / torsion - 1) * 100, " %)");
  CHECK(std::abs(w[0] / bending - 1) < 0.01);
  CHECK(std::abs(w[which] / torsion - 1) < 0.01);
}
