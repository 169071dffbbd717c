// Rigid polygonal solids (core/polygon.hpp, WallParticles::add_solid): the polygon
// checks and geometry, the particles' layout, and a tank at rest with a sloped floor
// and an obstacle on it, with either wall model for the tank.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include <sphfem/io/checkpoint.hpp>
#include <sphfem/sph.hpp>

using namespace sphfem;
using namespace sphfem::sph;
using S = Space2d;
using V = S::Vector;

namespace {
const double g = 9.81;

Polygon<S> poly(std::vector<V> v) { return Polygon<S>{std::move(v)}; }

using RestFluid = Fluid<S, CubicSpline<S>, Tait, Monaghan, XSPH, DeltaSph>;
const double rest_dx = 0.01, rest_H = 0.4;

// Water to H = 0.4 m in a 1 m x 0.8 m open tank, around `solids`, at rest, dx = H/40,
// with the tank's planes as `model`.
RestFluid tank_at_rest(WallModel model, const std::vector<Polygon<S>>& solids) {
  const Tait eos{.rho0 = 1000, .c0 = default_sound_speed(g, rest_H)};
  FluidParams<S> params{.h = 1.33 * rest_dx, .dx = rest_dx, .gravity = V(0, -g),
                        .tank = {.box = Box<S>{V(0, 0), V(1, 0.8)}}, .wall_model = model, .solids = solids};
  auto water = water_block(Box<S>{V(0, 0), V(1, rest_H)}, rest_dx, eos, g);
  remove_in_solids(water, solids, 0.0);
  return RestFluid(water, params, eos, Monaghan{}, XSPH{}, DeltaSph{.delta = 0.1});
}
}  // namespace

TEST_CASE("A polygon is checked for being simple, and its inside and nearest boundary point are exact") {
  const auto msg = [](const Polygon<S>& p) {
    try {
      p.validate("test", "solid");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  CHECK(msg(poly({V(0, 0), V(1, 0)})) == "sphfem::test: solid must have >= 3 vertices (got 2)");
  CHECK(msg(poly({V(0, 0), V(1, 0), V(std::nan(""), 1)})) == "sphfem::test: solid must have finite vertices (got vertex 2)");
  CHECK(msg(poly({V(0, 0), V(1, 0), V(1, 0), V(0, 1)})) ==
        "sphfem::test: solid must have no edge of zero length (got edge 1 from vertex 1 to 2)");
  CHECK(msg(poly({V(0, 0), V(1, 0), V(2, 0)})).find("enclose a non-zero area") != std::string::npos);
  CHECK(msg(poly({V(0, 0), V(2, 2), V(2, 0), V(0, 1)})) == "sphfem::test: solid must not intersect itself (got edges 0 and 2)");
  CHECK(msg(poly({V(0, 0), V(2, 0), V(1, 0), V(1, 1)})).find("fold back") != std::string::npos);
  // An L (concave at (1, 1)), clockwise: accepted, inside test and distances exact.
  const Polygon<S> l = poly({V(0, 0), V(0, 2), V(1, 2), V(1, 1), V(2, 1), V(2, 0)});
  CHECK(msg(l) == "accepted");
  CHECK(l.signed_area() == doctest::Approx(-3.0));
  CHECK(l.contains(V(0.5, 1.5)));
  CHECK_FALSE(l.contains(V(1.5, 1.5)));  // the notch
  CHECK(l.contains(V(1.5, 0.5)));
  CHECK((l.nearest(V(1.5, 1.3)) - V(1.5, 1.0)).norm() < 1e-15);
  CHECK((l.nearest(V(1.2, 1.3)) - V(1.0, 1.3)).norm() < 1e-15);
  CHECK((l.nearest(V(3, 1.5)) - V(2, 1)).norm() < 1e-15);  // a vertex
  CHECK(l.boundary_distance(V(0.5, 0.25)) == doctest::Approx(0.25));
  CHECK(overlap(l, rectangle(Box<S>{V(1.5, 0.5), V(3, 3)})));
  CHECK_FALSE(overlap(l, rectangle(Box<S>{V(1.2, 1.2), V(3, 3)})));
  CHECK(overlap(l, rectangle(Box<S>{V(0.2, 0.2), V(0.4, 0.4)})));  // one inside the other
}

TEST_CASE("A solid's particles fill the band within the support of its wetted edges, with the normals to them") {
  const double dx = 0.01;
  const Tank<S> tank{.box = Box<S>{V(0, 0), V(1, 1)}};
  WallParticles<S> w;
  // 12 dx by 10 dx, on the lattice, away from the walls: all sites but the core
  // deeper than 3 dx, (12 - 6) x (10 - 6).
  w.add_solid(rectangle(Box<S>{V(0.3, 0.3), V(0.42, 0.4)}), tank, dx, 3, 1000.0, true, 0.0266);
  CHECK(w.size() == 12 * 10 - 6 * 4);
  int left = 0;
  for (Index k = 0; k < w.size(); ++k) {
    CHECK(w.mass(k) == doctest::Approx(1000 * dx * dx));
    CHECK(w.mask(k) == 0u);
    CHECK(std::abs(w.normal(k).norm() - 1) < 1e-12);
    const V x = w.position(k);
    if (x.x() < 0.3 + dx && x.y() > 0.3 + 3 * dx && x.y() < 0.4 - 3 * dx) {
      CHECK((w.normal(k) - V(1, 0)).norm() < 1e-12);  // into the solid, from its left edge
      ++left;
    }
  }
  CHECK(left == 4);
  // Standing on the floor (a mirror wall): the base is not wetted, the band is
  // measured from the sides and the top only, and the sites within the support of
  // the floor get their images below it.
  WallParticles<S> on_floor;
  on_floor.add_solid(rectangle(Box<S>{V(0.3, 0.0), V(0.42, 0.1)}), tank, dx, 3, 1000.0, true, 0.0266);
  Index below = 0, above = 0;
  for (Index k = 0; k < on_floor.size(); ++k) {
    const V x = on_floor.position(k);
    if (x.y() < 0) {
      ++below;
      CHECK(on_floor.mask(k) == 1u << 2);  // lower wall of axis 1
    } else {
      ++above;
      CHECK(on_floor.normal(k).y() < 0.5);  // never from the base
    }
  }
  CHECK(above == 12 * 10 - 6 * 7);
  CHECK(below == 3 * 6);  // the three rows within 2.66 dx of the floor, side bands only
  // With fixed wall particles for the tank the images are left to the tank's own.
  WallParticles<S> fixed;
  fixed.add_solid(rectangle(Box<S>{V(0.3, 0.0), V(0.42, 0.1)}), tank, dx, 3, 1000.0, false, 0.0266);
  CHECK(fixed.size() == above);
  CHECK_THROWS_WITH_AS(fixed.add_solid(poly({V(0, 0), V(2, 2), V(2, 0), V(0, 1)}), tank, dx, 3, 1000.0, false, 0.0),
                       "sphfem::sph::WallParticles::add_solid: solid must not intersect itself (got edges 0 and 2)",
                       std::invalid_argument);
}

TEST_CASE("A fluid refuses solids that overlap and particles inside a solid") {
  const double dx = 0.02;
  const Tait eos{.rho0 = 1000, .c0 = 20};
  const Tank<S> tank{.box = Box<S>{V(0, 0), V(1, 1)}};
  FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g), .tank = tank};
  params.solids = {rectangle(Box<S>{V(0.6, 0), V(0.8, 0.2)}), rectangle(Box<S>{V(0.7, 0.1), V(0.9, 0.3)})};
  const auto water = water_block(Box<S>{V(0, 0), V(0.4, 0.4)}, dx, eos, g);
  CHECK_THROWS_WITH_AS(Fluid<S>(water, params, eos),
                       "sphfem::sph::Fluid: solids[1] must not overlap another solid (got solids[0])", std::invalid_argument);
  params.solids = {rectangle(Box<S>{V(0.3, 0), V(0.5, 0.2)})};
  CHECK_THROWS_AS(Fluid<S>(water, params, eos), std::invalid_argument);
  auto cleared = water;
  CHECK(remove_in_solids(cleared, params.solids, 0.0) == 5 * 10);
  CHECK_NOTHROW(Fluid<S>(cleared, params, eos));
  params.motions = {SolidMotion<S>{}, SolidMotion<S>{}};
  CHECK_THROWS_WITH_AS(Fluid<S>(cleared, params, eos),
                       "sphfem::sph::Fluid: motions must be empty or one per solid (got 2 motions for 1 solids)",
                       std::invalid_argument);
  params.motions = {SolidMotion<S>::ramp(V(0, -1), 0.0, 0.1)};  // into the floor
  CHECK_THROWS_WITH_AS(Fluid<S>(cleared, params, eos),
                       "sphfem::sph::Fluid: motions[0] must keep the solid inside the tank's solid walls (got a vertex "
                       "reaches (0.3, -0.1))",
                       std::invalid_argument);
  params.motions = {SolidMotion<S>{.times = {0.1, 0.1}, .offsets = {V(0, 0), V(0, 0)}}};
  CHECK_THROWS_WITH_AS(Fluid<S>(cleared, params, eos),
                       "sphfem::sph::Fluid: motions[0] must have finite, strictly ascending times (got times[1] = 0.1)",
                       std::invalid_argument);
}

TEST_CASE("A tank at rest with a sloped floor and an obstacle stays at rest, hydrostatic near the solids") {
  // Tank 1 m x 0.8 m, water to H = 0.4 m; a slope from (0, 0.2) to (0.5, 0) against
  // the left wall (1 in 2.5: its edge is off the lattice), and a 0.1 m x 0.15 m
  // obstacle on the floor at x = 0.7 (a step with two convex corners at its top and
  // two concave ones at its base). dx = H/40.
  const double dx = rest_dx, H = rest_H;
  const std::vector<Polygon<S>> solids{poly({V(0, 0), V(0.5, 0), V(0, 0.2)}), rectangle(Box<S>{V(0.7, 0), V(0.8, 0.15)})};
  for (const WallModel model : {WallModel::mirror, WallModel::fixed_particles}) {
    CAPTURE(static_cast<int>(model));
    RestFluid fluid = tank_at_rest(model, solids);
    double v_peak = 0;
    while (fluid.time() < 1.0) {
      fluid.step_adaptive();
      v_peak = std::max(v_peak, static_cast<double>(fluid.max_speed()));
    }
    const double v_max = fluid.max_speed(), ref = std::sqrt(g * H);
    REQUIRE(first_inside(solids, fluid.particles()) < 0);
    // Probes 3 dx from each solid: above the middle of the slope, beside the
    // obstacle's left face, above its top, and in the open water for comparison.
    const Probes probes(fluid);
    const V slope_mid(0.25, 0.1), slope_n = V(0.2, 0.5).normalized();
    const std::vector<V> at{slope_mid + 3 * dx * slope_n, V(0.7 - 3 * dx, 0.08), V(0.75, 0.15 + 3 * dx), V(0.6, 0.2)};
    double worst = 0;
    for (const V& x : at) {
      const double p = probes.pressure_at(x), exact = 1000 * g * (H - x.y());
      MESSAGE("probe (", x.x(), ", ", x.y(), "): p = ", p, " Pa, rho g (H - y) = ", exact, " (", 100 * (p / exact - 1), " %)");
      worst = std::max(worst, std::abs(p / exact - 1));
    }
    MESSAGE("wall model ", static_cast<int>(model), ": ", fluid.particles().size(), " particles, ", fluid.wall_particles().size(),
            " wall particles; max |v| at t = 1 s ", 100 * v_max / ref, " % of sqrt(gH) (peak ", 100 * v_peak / ref,
            " %); put back out of a solid: ", fluid.solid_crossings());
    CHECK(v_max < 1e-3 * ref);
    CHECK(worst < 0.02);
    CHECK(fluid.solid_crossings() == 0);
  }
}

TEST_CASE("A dam break over an obstacle and up a slope: no particle ends a step inside a solid") {
  // Lobovsky's column (H = 0.3 m, 0.6 m wide, at the right of a 1.6 m tank) at
  // H/dx = 30 with the scene's numerics, released towards a 0.1 m x 0.1 m obstacle
  // and a 1 in 2 slope against the left wall; 1.5 s (the surge passes the obstacle,
  // runs up the slope and falls back). Checked at the end of every step: no particle
  // deeper than dx/2 inside a solid (the wall particles' first layer; the skin of
  // `reflect_out_of_solids`). Counted: the particles that got that deep during a
  // drift and were put back. Measured: 12 (mirror tank walls) and 25 (wall particles)
  // in about 12 000 steps of 1 800 particles, within 1 in 10^5 particle-steps.
  const double dx = 0.01, H = 0.3;
  const Tait eos{.rho0 = 1000, .c0 = 10 * std::sqrt(2 * g * H)};
  const std::vector<Polygon<S>> solids{poly({V(0, 0), V(0.4, 0), V(0, 0.2)}), rectangle(Box<S>{V(0.6, 0), V(0.7, 0.1)})};
  for (const WallModel model : {WallModel::mirror, WallModel::fixed_particles}) {
    CAPTURE(static_cast<int>(model));
    FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g), .tank = {.box = Box<S>{V(0, 0), V(1.6, 0.8)}},
                          .wall_model = model, .solids = solids};
    Fluid<S, CubicSpline<S>, Tait, Monaghan, XSPH, DeltaSph> fluid(water_block(Box<S>{V(1.0, 0), V(1.6, H)}, dx, eos, g),
                                                                  params, eos, Monaghan{.alpha = 0.05, .beta = 0}, XSPH{},
                                                                  DeltaSph{.delta = 0.1});
    const double mass = fluid.total_mass();
    long steps = 0, inside = 0;
    double x_min = 1.0;
    while (fluid.time() < 1.5) {
      fluid.step_adaptive();
      ++steps;
      inside += first_inside(solids, fluid.particles(), dx / 2) >= 0 ? 1 : 0;
      x_min = std::min(x_min, static_cast<double>(fluid.particles().x().row(0).minCoeff()));
    }
    const double rate = static_cast<double>(fluid.solid_crossings()) / (static_cast<double>(steps) * 1800);
    MESSAGE("wall model ", static_cast<int>(model), ": ", steps, " steps, ", fluid.solid_crossings(),
            " particles put back out of a solid (", rate, " per particle-step); leftmost particle reached x = ", x_min);
    CHECK(inside == 0);
    CHECK(rate < 1e-5);
    CHECK(x_min < 0.3);  // the surge did reach the slope, beyond the obstacle
    CHECK(fluid.total_mass() == doctest::Approx(mass).epsilon(1e-14));
  }
}

TEST_CASE("The pressure load on submerged solids at rest: buoyancy on a free block, the water's weight on an obstacle") {
  // Tank 1 m x 0.8 m, water to H = 0.4 m, dx = H/40, after 1 s at rest. A block
  // 0.1 m x 0.1 m held at mid-depth carries the buoyancy rho g V upwards (Archimedes:
  // no dependence on the surface); an obstacle 0.1 m wide and 0.15 m high on the floor
  // carries the weight of the water above it, rho g (H - 0.15) 0.1 downwards (its
  // base is not wetted), and no horizontal force. Measured (mirror planes, wall
  // particles): buoyancy -0.67 %, +0.18 %; the obstacle's load -0.36 %, +0.07 %.
  const double H = rest_H;
  const std::vector<Polygon<S>> solids{rectangle(Box<S>{V(0.45, 0.1), V(0.55, 0.2)}),
                                       rectangle(Box<S>{V(0.75, 0), V(0.85, 0.15)})};
  for (const WallModel model : {WallModel::mirror, WallModel::fixed_particles}) {
    CAPTURE(static_cast<int>(model));
    RestFluid fluid = tank_at_rest(model, solids);
    while (fluid.time() < 1.0) fluid.step_adaptive();
    const auto loads = fluid.solid_loads();
    REQUIRE(loads.size() == 2);
    const double buoyancy = 1000 * g * 0.1 * 0.1, weight = 1000 * g * (H - 0.15) * 0.1;
    MESSAGE("wall model ", static_cast<int>(model), ": block F = (", loads[0].force.x(), ", ", loads[0].force.y(),
            ") N/m against (0, ", buoyancy, "), moment ", loads[0].moment, " N m/m; obstacle F = (", loads[1].force.x(), ", ",
            loads[1].force.y(), ") against (0, ", -weight, ")");
    CHECK(loads[0].force.y() == doctest::Approx(buoyancy).epsilon(0.01));
    CHECK(std::abs(loads[0].force.x()) < 0.01 * buoyancy);
    CHECK(std::abs(loads[0].moment) < 0.01 * buoyancy * 0.05);
    CHECK(loads[1].force.y() == doctest::Approx(-weight).epsilon(0.01));
  }
}

TEST_CASE("A piston pushed into the water at 5 cm/s raises the level by the volume it displaces, and no particle passes it") {
  // Water 0.8 m long and H = 0.3 m deep against a piston (a rigid solid 5 cm thick
  // standing on the floor) that moves 5 cm towards it between t = 0.2 s and 1.2 s:
  // the level rises by H (0.8/0.75 - 1) = 20 mm. Measured as the mean of 15 water
  // gauges across the basin (the first sloshing mode averages out), at t = 2 s against
  // t = 0; the gauges read the top particles, so a tolerance of dx/5. Every step: no
  // particle beyond the piston's face. The load on the piston at t = 0 is the
  // hydrostatic thrust rho g H^2 / 2. Measured (mirror planes, wall particles): rise
  // 20.2 and 21.3 mm, thrust -0.91 %, no particle put back.
  const double dx = 0.01, H = 0.3;
  const Tait eos{.rho0 = 1000, .c0 = default_sound_speed(g, H)};
  const std::vector<Polygon<S>> solids{rectangle(Box<S>{V(0.8, 0), V(0.85, 0.5)})};
  const auto level = [&](const auto& fluid) {
    const Probes probes(fluid);
    double sum = 0;
    int n = 0;
    for (double x = 0.025; x < 0.745; x += 0.05, ++n) sum += probes.water_height_at(V(x, 0), dx);
    return sum / n;
  };
  for (const WallModel model : {WallModel::mirror, WallModel::fixed_particles}) {
    CAPTURE(static_cast<int>(model));
    FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g), .tank = {.box = Box<S>{V(0, 0), V(1.0, 0.6)}},
                          .wall_model = model, .solids = solids,
                          .motions = {SolidMotion<S>::ramp(V(-0.05, 0), 0.2, 1.2)}};
    Fluid<S, CubicSpline<S>, Tait, Monaghan, XSPH, DeltaSph> fluid(water_block(Box<S>{V(0, 0), V(0.8, H)}, dx, eos, g),
                                                                  params, eos, Monaghan{}, XSPH{}, DeltaSph{.delta = 0.1});
    const double level0 = level(fluid), thrust0 = fluid.solid_loads()[0].force.x();
    long beyond = 0;
    while (fluid.time() < 2.0) {
      fluid.step_adaptive();
      const double face = 0.8 + params.motions[0].offset(fluid.time()).x();
      beyond += fluid.particles().x().row(0).maxCoeff() >= face ? 1 : 0;
    }
    const double rise = level(fluid) - level0, thrust = 0.5 * 1000 * g * H * H;
    MESSAGE("wall model ", static_cast<int>(model), ": level rise ", 1000 * rise, " mm (20 mm displaced), thrust at t = 0 ",
            thrust0, " N/m against ", thrust, " (", 100 * (thrust0 / thrust - 1), " %), particles put back ",
            fluid.solid_crossings());
    CHECK(std::abs(rise - 0.02) < dx / 5);
    CHECK(beyond == 0);
    CHECK(thrust0 == doctest::Approx(thrust).epsilon(0.01));
  }
}

TEST_CASE("A solid's load is read from the particles as they are after a hand-over and after a checkpoint") {
  // The loads search the fluid particles near each solid particle through the cell
  // list of the last evaluation; a set handed in by replace_particles (as a rank's
  // exchange does) or read from a checkpoint is not in that list's order.
  const std::vector<Polygon<S>> block{rectangle(Box<S>{V(0.4, 0), V(0.6, 0.1)})};
  RestFluid f = tank_at_rest(WallModel::mirror, block);
  for (int k = 0; k < 20; ++k) f.step(f.stable_dt());
  const SolidLoad<S> want = f.solid_loads()[0];
  REQUIRE(want.force.norm() > 10.0);
  // The same particles in reverse order: the same pairs, summed in another order.
  const Index n = f.particles().size();
  std::vector<Index> order(static_cast<std::size_t>(n));
  std::iota(order.rbegin(), order.rend(), Index(0));
  Particles<S> reversed = f.particles();
  reversed.reorder(order);
  std::vector<double> xs;
  for (Index i : order)
    for (int d = 0; d < 2; ++d) xs.push_back(f.xsph(i)[d]);
  f.replace_particles(reversed, xs);
  const SolidLoad<S> handed = f.solid_loads()[0];
  CHECK((handed.force - want.force).norm() <= 1e-12 * want.force.norm());
  CHECK(std::abs(handed.moment - want.moment) <= 1e-12 * want.force.norm());
  // Read back into a fluid built from the scene (its cell list of the start): the bits
  // of the fluid it was written from.
  io::CheckpointWriter w;
  w(f);
  RestFluid g = tank_at_rest(WallModel::mirror, block);
  io::CheckpointReader r(w.bytes(), "mem");
  r(g);
  r.finish();
  const SolidLoad<S> read = g.solid_loads()[0];
  CHECK(read.force == handed.force);
  CHECK(read.moment == handed.moment);
}
