// The structure's energy balance (fem::Energy): work of the loads = kinetic + strain
// + Rayleigh dissipation + the integrator's own (algorithmic) dissipation +
// residual. Checked on the paper's 10 mm plate under a tip load that switches on
// and off, for the three implicit settings the coupled runs use.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include <sphfem/fem.hpp>
#include <sphfem/scenes/paper.hpp>

using S = sphfem::Space2d;
using sphfem::Index;
namespace fem = sphfem::fem;
using VectorX = Eigen::VectorXd;
using Eas = fem::Q4Eas<S>;

namespace {

// The paper's 10 mm plate with its base at the origin, coarsened to 2 x 12, clamped at the bottom.
fem::Structure<S, Eas> plate(bool nonlinear) {
  sphfem::scenes::Plate spec = sphfem::scenes::paper_plate();
  spec.shape.x0 = 0;
  spec.nx = 2;
  spec.ny = 12;
  const fem::Rectangle<S> r = sphfem::scenes::plate_rectangle<S>(spec);
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::bottom));
  return {fem::make_rectangle(r), sphfem::scenes::plate_material<S>(spec), c, {.nonlinear = nonlinear}};
}

struct Balance {
  double peak_energy = 0;    // largest kinetic + strain, J/m
  double max_residual = 0;   // largest |residual|, J/m
  double algorithmic = 0;    // at the end, J/m
  double min_step_algorithmic = 0;  // most negative step value (energy created by the integrator), J/m
  double work = 0;           // at the end, J/m
  double dissipated = 0;     // at the end, J/m
};

// A horizontal tip load of `force` N/m for 0.05 s, then free vibration to 0.15 s,
// Δt = 2e-4 s (the plate's highest modes have ωΔt far above 1, so Wilson-θ's
// dissipation works on them from the first step).
template <class Solver>
Balance run(Solver p, double force) {
  const Index tip = p.nearest_node({0.005, 0.1});
  VectorX f = VectorX::Zero(p.num_dofs());
  Balance b;
  const double dt = 2e-4;
  for (int k = 0; k < 750; ++k) {
    f[2 * tip] = k < 250 ? force : 0.0;
    p.step(dt, f);
    const fem::Energy e = p.energy();
    b.peak_energy = std::max(b.peak_energy, e.kinetic + e.strain);
    b.max_residual = std::max(b.max_residual, std::abs(e.residual()));
    b.min_step_algorithmic = std::min(b.min_step_algorithmic, e.step_algorithmic);
  }
  const fem::Energy e = p.energy();
  b.algorithmic = e.algorithmic;
  b.work = e.external_work;
  b.dissipated = e.dissipated;
  return b;
}

}  // namespace

TEST_CASE("Newmark average acceleration has no algorithmic dissipation and its balance closes to round-off (linear)") {
  using P = fem::Solver<S, Eas, fem::Newmark, fem::NoDamping>;
  const Balance b = run(P(plate(false), fem::Newmark{.beta = 0.25, .gamma = 0.5}), 5.0);
  MESSAGE("Newmark 1/2, 1/4 linear: peak energy ", b.peak_energy, " J/m, algorithmic ", b.algorithmic,
          " J/m, max |residual| ", b.max_residual, " J/m");
  REQUIRE(b.peak_energy > 1e-4);
  // Both are round-off: 1e-12 of the energy is 10^4 times what double precision leaves.
  CHECK(std::abs(b.algorithmic) < 1e-10 * b.peak_energy);
  CHECK(b.max_residual < 1e-10 * b.peak_energy);
}

TEST_CASE("Wilson-theta removes energy every step; the balance books it as algorithmic and closes to round-off (linear)") {
  using P = fem::Solver<S, Eas, fem::WilsonTheta, fem::NoDamping>;
  const Balance b = run(P(plate(false), fem::WilsonTheta{.theta = 1.42}), 5.0);
  MESSAGE("Wilson-theta 1.42 linear: peak energy ", b.peak_energy, " J/m, algorithmic ", b.algorithmic,
          " J/m (", 100 * b.algorithmic / b.peak_energy, " % of the peak), most negative step ", b.min_step_algorithmic,
          ", max |residual| ", b.max_residual, " J/m");
  // 0.13 % here (the tip load excites mostly the low modes, which θ = 1.42 barely
  // damps at Δt/T ≈ 0.002): a real share, 10^9 times round-off.
  CHECK(b.algorithmic > 3e-4 * b.peak_energy);
  CHECK(b.min_step_algorithmic > -1e-4 * b.peak_energy);
  CHECK(b.max_residual < 1e-10 * b.peak_energy);
}

TEST_CASE("Rayleigh damping is booked as dissipation, not as algorithmic, with Newmark average acceleration (nonlinear)") {
  using P = fem::Solver<S, Eas, fem::Newmark, fem::RayleighModal>;
  const Balance b = run(P(plate(true), fem::Newmark{.beta = 0.25, .gamma = 0.5}, fem::RayleighModal{.zeta = 0.12}), 20.0);
  MESSAGE("Newmark 1/2, 1/4 nonlinear, zeta 0.12: peak energy ", b.peak_energy, " J/m, dissipated ", b.dissipated,
          " J/m, algorithmic ", b.algorithmic, " J/m, max |residual| ", b.max_residual, " J/m");
  CHECK(b.dissipated > 0.1 * b.peak_energy);
  // Not zero: the nonlinear damping matrix C = α₀M + α₁K_T(u) is refreshed at each
  // begin_step, so the state a step starts from met its equation of motion with the
  // previous step's C. That lag is the integrator's, and small: 0.25 % of the
  // Rayleigh dissipation here.
  CHECK(std::abs(b.algorithmic) < 0.01 * b.dissipated);
  // The trapezoidal rule on the nonlinear internal force (third order in Δu): 8e-6 of the peak here.
  CHECK(b.max_residual < 5e-5 * b.peak_energy);
}

TEST_CASE("Newmark gamma > 1/2 dissipates algorithmically; the nonlinear balance's residual stays small") {
  using P = fem::Solver<S, Eas, fem::Newmark, fem::NoDamping>;
  const Balance b = run(P(plate(true), fem::Newmark{.beta = 0.3025, .gamma = 0.6}), 20.0);
  MESSAGE("Newmark 0.6, 0.3025 nonlinear: peak energy ", b.peak_energy, " J/m, algorithmic ", b.algorithmic,
          " J/m, max |residual| ", b.max_residual, " J/m");
  CHECK(b.algorithmic > 5e-3 * b.peak_energy);  // 2.1 % here
  CHECK(b.max_residual < 1e-4 * b.peak_energy);  // 2.3e-5 here
}
