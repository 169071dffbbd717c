// The cubic spline with the Thomas–Couchman flat core (`sph::CubicSplineTC`): its
// derivative against the spline's, and what it is for: with mirror walls the
// spline lets the fluid's bottom layer settle onto the floor plane, where a particle
// coincides with its own ghost and feels no push from the wall; the flat core keeps
// the layer off it.
#include <doctest/doctest.h>

#include <cmath>

#include <sphfem/core/lanes.hpp>
#include <sphfem/sph.hpp>

using namespace sphfem;
using namespace sphfem::sph;

static_assert(Kernel<CubicSplineTC<Space2d>> && Kernel<CubicSplineTC<Space3d>>);

namespace {
/// Whether W lanes of r, on both sides of the core's edge, give the scalar bits.
template <int W, class Bound>
bool lanes_match(const Bound& bound, double h) {
  if constexpr (W == 1) {
    return true;  // no lanes on this target: the pair loops call the scalar function
  } else {
    Lanes<double, W> r{};
    for (int l = 0; l < W; ++l) r[l] = h * (0.3 + 0.5 * l);
    const Lanes<double, W> d = bound.derivative(r);
    bool same = true;
    for (int l = 0; l < W; ++l) same = same && d[l] == bound.derivative(double(r[l]));
    return same;
  }
}
}  // namespace

TEST_CASE("CubicSplineTC: W is the spline's, dW/dr the spline's for q >= 2/3 and -sigma/h below") {
  const CubicSpline<Space2d> spline;
  const CubicSplineTC<Space2d> flat;
  const double h = 0.0133;
  const double sig_ih = flat.bind(h).sig_ih;  // σ/h as the pair loops hold it
  int checked = 0;
  for (int k = 0; k <= 400; ++k) {
    const double r = 2.1 * h * k / 400;
    CHECK(flat.value(r, h) == spline.value(r, h));
    if (r / h >= 2.0 / 3.0) CHECK(flat.derivative(r, h) == spline.derivative(r, h));
    else CHECK(flat.derivative(r, h) == -sig_ih);
    ++checked;
  }
  CHECK(checked == 401);
  // The core meets the spline at q = 2/3, where the spline's |dW/dr| peaks (σ/h): no jump.
  const double q = 2.0 / 3.0;
  CHECK(std::abs(spline.derivative(q * h, h) / sig_ih + 1) < 1e-14);
  CHECK(lanes_match<native_lanes<double>>(flat.bind(h), h));
}

namespace {
/// Lobovský's column (0.6 × 0.3 m) in a 1.61 m tank with mirror walls at dx = 10 mm,
/// the numerics of examples/scenes/lobovsky_2014_h300.json (α = 0.05, XSPH 0.05,
/// δ-SPH 0.1, CFL 0.25), to t = 0.4 s (the surge reaches the far wall at 0.42 s): the fraction
/// of the floor layer (particles below dx) that lies within 0.1 dx of the floor.
template <class K>
double settled_fraction() {
  using S = Space2d;
  using V = S::Vector;
  const double dx = 0.01, H = 0.3, g = 9.81;
  const Tait eos{.rho0 = 1000, .c0 = default_sound_speed(g, H), .gamma = 7};
  FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g), .tank = {.box = Box<S>{V(0, 0), V(1.61, 0.8)}}};
  Fluid<S, K, Tait, Monaghan, XSPH, DeltaSph> fluid(water_block(Box<S>{V(0, 0), V(0.6, H)}, dx, eos, g), params, eos,
                                                    Monaghan{.alpha = 0.05, .beta = 0}, XSPH{.eps = 0.05},
                                                    DeltaSph{.delta = 0.1});
  while (fluid.time() < 0.4) fluid.step_adaptive();
  const auto x = fluid.particles().x();
  int layer = 0, on_floor = 0;
  for (Index i = 0; i < x.cols(); ++i) {
    if (x(1, i) >= dx) continue;
    ++layer;
    on_floor += x(1, i) < 0.1 * dx;
  }
  REQUIRE(layer > 50);
  return double(on_floor) / layer;
}
}  // namespace

TEST_CASE("With mirror walls the spline's bottom layer settles onto the floor plane; the flat core keeps it off") {
  const double spline = settled_fraction<CubicSpline<Space2d>>();
  const double flat = settled_fraction<CubicSplineTC<Space2d>>();
  MESSAGE("floor layer within 0.1 dx of the floor at t = 0.4 s: spline ", 100 * spline, " %, flat core ", 100 * flat, " %");
  // Reached: spline 45.7 %, flat core 4.3 % (docs/physics.md, "The kernel's core").
  CHECK(spline > 0.3);
  CHECK(flat < 0.1);
}
