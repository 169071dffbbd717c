// A tank's frame (sph::Fluid::set_gravity): the first sloshing mode of a rectangular
// tank, excited by a short horizontal push of the frame and left to slosh freely,
// has the frequency of linear potential theory, and the energy budget with the
// frame's work (gravity_work) closes.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <sphfem/sph.hpp>
#include <sphfem/sph/stability.hpp>

using namespace sphfem;
using namespace sphfem::sph;
using S = Space2d;
using V = S::Vector;

namespace {
const double g = 9.81;
// A 0.5 m tank with water 0.1 m deep, dx = h/20; α = 0.1 keeps the wave's damping
// small (the artificial viscosity α h c₀/8 is about 1e-3 m²/s).
constexpr double L = 0.5, depth = 0.1, dx = depth / 20;
using Slosh = Fluid<S, CubicSpline<S>, Tait, Monaghan>;

double centroid_x(const Slosh& f) {
  const auto x = f.particles().x();
  const auto m = f.particles().m();
  double mx = 0, ms = 0;
  for (Index i = 0; i < f.particles().size(); ++i) mx += m[i] * x(0, i), ms += m[i];
  return mx / ms;
}
}  // namespace

TEST_CASE("Sloshing: a push of the tank's frame leaves the first mode sloshing at sqrt(g k tanh(k h)); the energy budget closes") {
  const Tait eos{.rho0 = 1000, .c0 = default_sound_speed(g, depth)};
  const FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g), .tank = {.box = Box<S>{V(0, 0), V(L, 0.3)}}};
  Slosh fluid(water_block(Box<S>{V(0, 0), V(L, depth)}, dx, eos, g), params, eos, Monaghan{.alpha = 0.1});
  const double e0 = fluid_energy(fluid).total();
  // The frame accelerates by -0.5 m/s² along x for 0.2 s: the water feels +0.5 m/s².
  const double push = 0.5, push_time = 0.2, end = 3.7;
  std::vector<double> t, xc;
  double worst = -1e300;
  const double x_start = centroid_x(fluid);
  double x_release = 0;
  fluid.set_gravity(V(push, -g));
  while (fluid.time() < end) {
    const double dt = std::min<double>(fluid.stable_dt(), end - fluid.time());
    if (fluid.time() + dt >= push_time && fluid.gravity()[0] != 0) {
      x_release = centroid_x(fluid);
      fluid.set_gravity(V(0, -g));
    }
    fluid.step(dt);
    t.push_back(fluid.time());
    xc.push_back(centroid_x(fluid));
    worst = std::max(worst, fluid_energy(fluid).total() - fluid.gravity_work() - e0);
  }
  // The frame's work is that of the force M a over the centroid's travel while it
  // pushed, M a (X_c(τ) − X_c(0)) > 0.
  const double work = fluid.gravity_work();
  const double mass = fluid.total_mass();
  // Zero crossings of the centroid's swing about its mean, after the push.
  std::vector<double> late;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] > 0.5) late.push_back(xc[k]);
  double mean = 0;
  for (double v : late) mean += v;
  mean /= static_cast<double>(late.size());
  std::vector<double> crossings;
  for (std::size_t k = 1; k < t.size(); ++k)
    if (t[k - 1] > 0.5 && (xc[k - 1] - mean) * (xc[k] - mean) < 0)
      crossings.push_back(t[k - 1] + (t[k] - t[k - 1]) * (mean - xc[k - 1]) / (xc[k] - xc[k - 1]));
  REQUIRE(crossings.size() >= 5);
  const double period = 2 * (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  const double k1 = std::numbers::pi / L;
  const double theory = 2 * std::numbers::pi / std::sqrt(g * k1 * std::tanh(k1 * depth));
  double swing = 0;
  for (double v : late) swing = std::max(swing, std::abs(v - mean));
  MESSAGE("first sloshing mode: period ", period, " s (", crossings.size(), " crossings), linear theory ", theory,
          " s, error ", 100 * (period / theory - 1), " %; centroid swing ", 1e3 * swing, " mm; frame work ", work,
          " J/m, M a dX_c ", mass * push * (x_release - x_start), " J/m, largest E - W - E0 ", worst, " J/m");
  // 2.1 % short at h/20 (docs/validation.md, "Sloshing", with h/10 and h/40).
  CHECK(period == doctest::Approx(theory).epsilon(0.03));
  CHECK(work == doctest::Approx(mass * push * (x_release - x_start)).epsilon(1e-9));
  CHECK(work > 0);
  // The fluid never holds more than it was given (0.1 % of the work: the steps' own
  // error; the settling of the initial lattice and the viscosity only remove energy).
  CHECK(worst < 1e-3 * work);
  CHECK_THROWS_AS(fluid.set_gravity(V(std::nan(""), -g)), std::invalid_argument);
}
