// Fixed wall particles (sph/wall_particles.hpp): the layout, the pressure
// extrapolated from a hydrostatic fluid against rho g depth, a tank at rest, and
// the property they exist for: in a dam break along the floor no fluid particle
// settles onto the floor plane, where the mirror walls let the bottom layer collapse.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include <sphfem/sph.hpp>

using namespace sphfem;
using namespace sphfem::sph;
using S = Space2d;
using V = S::Vector;

namespace {
const double g = 9.81;

template <class Fl>
Index near_floor(const Fl& fluid, double band) {
  Index k = 0;
  for (Index i = 0; i < fluid.particles().size(); ++i) k += fluid.particles().x()(1, i) < band ? 1 : 0;
  return k;
}
}  // namespace

TEST_CASE("Wall particles fill the layers beyond every solid wall and its corners, and nothing beyond an open one") {
  const double dx = 0.05;
  const Tank<S> tank{.box = Box<S>{V(0, 0), V(1.0, 0.5)}};  // open top
  WallParticles<S> w;
  w.build(tank, dx, 3, 1000.0);
  // Floor with both lower corners: (20 + 2·3) × 3; each side wall 3 × 10.
  CHECK(w.size() == 26 * 3 + 2 * 3 * 10);
  std::set<std::pair<long, long>> sites;
  for (Index k = 0; k < w.size(); ++k) {
    const V x = w.position(k);
    CHECK_FALSE(tank.box.contains(x));
    CHECK(x.y() < 0.5);  // nothing above the open top
    CHECK(x.x() > -3 * dx);
    CHECK(x.x() < 1.0 + 3 * dx);
    CHECK(x.y() > -3 * dx);
    CHECK(w.mass(k) == doctest::Approx(1000.0 * dx * dx).epsilon(1e-12));
    sites.insert({std::lround(x.x() / dx - 0.5), std::lround(x.y() / dx - 0.5)});
  }
  CHECK(static_cast<Index>(sites.size()) == w.size());  // no site twice
  // A closed tank also fills the upper corners and the lid.
  WallParticles<S> closed;
  closed.build(Tank<S>{.box = tank.box, .walls = Tank<S>::closed()}, dx, 3, 1000.0);
  CHECK(closed.size() == 26 * 16 - 20 * 10);
  // A width that is not a whole number of dx: the wall's spacing is stretched to fit,
  // the mass follows the cell.
  WallParticles<S> odd;
  odd.build(Tank<S>{.box = Box<S>{V(0, 0), V(1.01, 0.5)}}, dx, 2, 1000.0);
  double floor_mass = 0;
  for (Index k = 0; k < odd.size(); ++k)
    if (odd.position(k).y() < 0 && odd.position(k).x() > 0 && odd.position(k).x() < 1.01) floor_mass += odd.mass(k);
  CHECK(floor_mass == doctest::Approx(1000.0 * 1.01 * 2 * dx).epsilon(1e-12));
  CHECK_THROWS_WITH_AS(w.build(tank, 0.0, 3, 1000.0), "sphfem::sph::WallParticles: dx must be finite and > 0 (got 0)",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(w.build(tank, dx, 0, 1000.0), "sphfem::sph::WallParticles: layers must be >= 1 (got 0)",
                       std::invalid_argument);
  const Tait eos{.rho0 = 1000, .c0 = 20};
  const FluidParams<S> bad{.h = 1.33 * dx, .dx = dx, .tank = tank, .wall_model = static_cast<WallModel>(7)};
  CHECK_THROWS_WITH_AS(Fluid<S>(water_block(Box<S>{V(0, 0), V(0.5, 0.2)}, dx, eos, g), bad, eos),
                       "sphfem::sph::Fluid: wall_model must be mirror or fixed_particles (got 7)", std::invalid_argument);
}

TEST_CASE("Under a hydrostatic block the wall particles carry rho g depth within 0.2 % (floor) and 0.01 % (side wall)") {
  const double dx = 0.02, H = 0.4, W = 0.6;
  const Tait eos{.rho0 = 1000, .c0 = default_sound_speed(g, H)};
  FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g), .tank = {.box = Box<S>{V(0, 0), V(W, 0.8)}},
                        .wall_model = WallModel::fixed_particles};
  Fluid<S> fluid(water_block(Box<S>{V(0, 0), V(W, H)}, dx, eos, g), params, eos, Monaghan{}, XSPH{});
  const auto& w = fluid.wall_particles();
  REQUIRE(w.size() > 0);
  CHECK(fluid.ghost_count() == w.size());
  double worst = 0;
  int checked = 0;
  for (Index k = 0; k < w.size(); ++k) {
    const V x = w.position(k);
    // The floor's two layers within reach of the fluid (the third, 2.5 dx deep, is
    // beyond the support of a particle that keeps dx/2 from the wall), away from the corners.
    if (x.y() > 0 || x.y() < -2 * dx || x.x() < 0.2 || x.x() > 0.4) continue;
    const double exact = 1000 * g * (H - x.y());
    worst = std::max(worst, std::abs(w.pressure(k) / exact - 1));
    ++checked;
  }
  MESSAGE(checked, " floor wall particles: largest deviation from rho g (H - y) ", 100 * worst, " %");
  CHECK(checked == 2 * 10);
  CHECK(worst < 0.002);  // measured 0.045 %
  // Side walls at mid-depth read the same hydrostatic profile.
  double side = 0;
  for (Index k = 0; k < w.size(); ++k) {
    const V x = w.position(k);
    if (x.x() > 0 || x.x() < -2 * dx || x.y() < 0.1 || x.y() > 0.3) continue;
    side = std::max(side, std::abs(w.pressure(k) / (1000 * g * (H - x.y())) - 1));
  }
  MESSAGE("left wall, 0.1 < y < 0.3: largest deviation ", 100 * side, " %");
  CHECK(side < 1e-4);  // measured 0.0023 %
}

TEST_CASE("A tank at rest with fixed wall particles stays at rest, its bottom layer at rho g (H - y) within 2 %") {
  const double dx = 0.02, H = 0.5, W = 0.5;
  const Tait eos{.rho0 = 1000, .c0 = default_sound_speed(g, H)};
  FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g), .tank = {.box = Box<S>{V(0, 0), V(W, 0.8)}},
                        .wall_model = WallModel::fixed_particles};
  Fluid<S> fluid(water_block(Box<S>{V(0, 0), V(W, H)}, dx, eos, g), params, eos, Monaghan{}, XSPH{});
  while (fluid.time() < 1.0) fluid.step_adaptive();
  const auto& p = fluid.particles();
  const double v_max = p.v().colwise().norm().maxCoeff();
  double p_sum = 0, y_sum = 0, y_min = 1;
  int k = 0;
  for (Index i = 0; i < p.size(); ++i) {
    y_min = std::min(y_min, p.x()(1, i));
    if (p.x()(1, i) < dx) p_sum += p.p()[i], y_sum += p.x()(1, i), ++k;
  }
  const double p_bottom = p_sum / k, y_bottom = y_sum / k;
  const double p_exact = 1000 * g * (H - y_bottom);
  MESSAGE("after t = ", fluid.time(), " s: max |v| = ", 100 * v_max / std::sqrt(g * H), " % of sqrt(gH); bottom layer (",
          k, " particles, mean y = ", y_bottom / dx, " dx, lowest ", y_min / dx, " dx) p = ", p_bottom,
          " Pa vs rho g (H - y) = ", p_exact, " (", 100 * (p_bottom / p_exact - 1), " %)");
  CHECK(v_max < 1e-3 * std::sqrt(g * H));  // measured 0.035 %
  CHECK(std::abs(p_bottom / p_exact - 1) < 0.02);  // measured -0.20 %
  CHECK(y_min > 0.4 * dx);  // the bottom layer keeps its place above the floor
}

TEST_CASE("In a dam break along the floor the wall particles keep most of the bottom layer off the floor plane") {
  // Lobovsky's tank (H = 0.3 m) at H/dx = 30 with the scene's numerics (alpha = 0.05,
  // delta-SPH 0.1): the surge runs along the floor, hits the right wall and falls
  // back (t sqrt(g/H) = 5.7 at t = 1 s). Counted every step: particles within 0.1 dx
  // of the floor plane. With mirror walls the bottom layer settles there (a particle
  // on the plane meets its own image, whose kernel gradient is zero). Wall particles
  // push with the fluid's pressure, so the film of the surge at p ~ 0 can still reach
  // the floor: the count falls, it does not vanish. Measured: mean 63.3 (mirror)
  // against 8.4 (wall particles), 115 against 4 at t = 1 s.
  const double dx = 0.01, H = 0.3;
  const Tait eos{.rho0 = 1000, .c0 = 10 * std::sqrt(2 * g * H)};
  auto run = [&](WallModel model) {
    FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g), .tank = {.box = Box<S>{V(0, 0), V(1.61, 0.8)}},
                          .wall_model = model};
    Fluid<S, CubicSpline<S>, Tait, Monaghan, XSPH, DeltaSph> fluid(water_block(Box<S>{V(0, 0), V(0.6, H)}, dx, eos, g),
                                                                  params, eos, Monaghan{.alpha = 0.05, .beta = 0}, XSPH{},
                                                                  DeltaSph{.delta = 0.1});
    double sum = 0;
    long steps = 0;
    while (fluid.time() < 1.0) {
      fluid.step_adaptive();
      sum += static_cast<double>(near_floor(fluid, 0.1 * dx)), ++steps;
    }
    REQUIRE(fluid.particles().size() == 1800);
    return std::pair{sum / static_cast<double>(steps), near_floor(fluid, 0.1 * dx)};
  };
  const auto [mirror_mean, mirror_end] = run(WallModel::mirror);
  const auto [fixed_mean, fixed_end] = run(WallModel::fixed_particles);
  MESSAGE("particles within 0.1 dx of the floor, mean over the steps (at t = 1 s): mirror ", mirror_mean, " (",
          mirror_end, "), wall particles ", fixed_mean, " (", fixed_end, ")");
  CHECK(mirror_mean > 30);  // the failure is there with mirrors
  CHECK(fixed_mean < mirror_mean / 4);
  CHECK(fixed_end < mirror_end / 4);
}
