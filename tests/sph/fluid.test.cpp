#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <sphfem/sph.hpp>

using namespace sphfem;
using namespace sphfem::sph;
using S = Space2d;
using V = S::Vector;

// "No" policies cost nothing: the policy bundle of a plain fluid is just its EOS.
static_assert(sizeof(NoViscosity) == 1 && sizeof(NoXsph) == 1 && sizeof(NoDiffusion) == 1 && sizeof(LeapFrog) == 1);
static_assert(sizeof(Fluid<S, CubicSpline<S>, Tait, NoViscosity, NoXsph, NoDiffusion, LeapFrog>::Models) == sizeof(Tait));
static_assert(sizeof(Fluid<S, WendlandC2<S>, Linear, NoViscosity, NoXsph, NoDiffusion, LeapFrog>::Models) == sizeof(Linear));
static_assert(EquationOfState<Tait> && EquationOfState<Linear> && !EquationOfState<int>);
static_assert(ArtificialViscosity<Monaghan> && XsphPolicy<XSPH> && DensityDiffusion<DeltaSph>);
static_assert(FluidIntegrator<LeapFrog> && FluidIntegrator<Verlet<S>>);

namespace {

const double g = 9.81;

/// A small 2-D dam break: column 0.4 × 0.8 in a 1.6 × 1.2 tank.
auto small_dam_break(double dx) {
  const Tait eos{.rho0 = 1000, .c0 = default_sound_speed(g, 0.8)};
  FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g), .tank = {.box = Box<S>{V(0, 0), V(1.6, 1.2)}}};
  return Fluid<S>(water_block(Box<S>{V(0, 0), V(0.4, 0.8)}, dx, eos, g), params, eos, Monaghan{}, XSPH{});
}

}  // namespace

TEST_CASE("Momentum is conserved to round-off in a wall-free box without gravity") {
  const double dx = 0.02;
  const Tait eos{.rho0 = 1000, .c0 = 20};
  auto block = water_block(Box<S>{V(0.4, 0.4), V(0.8, 0.8)}, dx, eos, 0.0);
  std::mt19937 rng(3);
  std::normal_distribution<double> u(0, 0.5);
  for (Index i = 0; i < block.size(); ++i) {
    block.v().col(i) = V(u(rng), u(rng));
    block.rho()[i] = 1000 * (1 + 0.01 * u(rng));  // pressure differences drive the flow
  }
  FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .tank = {.box = Box<S>{V(0, 0), V(1.2, 1.2)}, .walls = Tank<S>::none()}};
  Fluid<S> fluid(std::move(block), params, eos);
  auto momentum = [&] {
    const auto& p = fluid.particles();
    Eigen::Vector2d mv = Eigen::Vector2d::Zero();
    double scale = 0;
    for (Index i = 0; i < p.size(); ++i) mv += p.m()[i] * p.v().col(i), scale += p.m()[i] * p.v().col(i).norm();
    return std::pair{mv, scale};
  };
  const auto [p0, scale] = momentum();
  double work = 0;  // the momentum exchanged, to show the test is not trivial
  for (int s = 0; s < 200; ++s) {
    fluid.step(2e-4);
    const auto& p = fluid.particles();
    for (Index i = 0; i < p.size(); ++i) work += p.m()[i] * p.a().col(i).norm() * 2e-4;
  }
  const auto [p1, scale1] = momentum();
  MESSAGE("momentum drift ", (p1 - p0).norm(), " kg m/s against sum m|v| = ", scale, ", exchanged ", work);
  CHECK((p1 - p0).norm() < 1e-12 * work);
  CHECK(work > 0.1 * scale);
}

TEST_CASE("A run gives identical results on 1 and 2 threads") {
  auto run = [](int threads) {
    set_num_threads(threads);
    auto fluid = small_dam_break(0.02);
    for (int s = 0; s < 150; ++s) fluid.step_adaptive();
    return fluid;
  };
  const auto f1 = run(1);
  const auto f2 = run(2);
  set_num_threads(2);
  const auto& p1 = f1.particles();
  const auto& p2 = f2.particles();
  REQUIRE(p1.size() == p2.size());
  CHECK(f1.time() == f2.time());
  CHECK((p1.id() - p2.id()).cwiseAbs().maxCoeff() == 0);
  CHECK((p1.x() - p2.x()).cwiseAbs().maxCoeff() == 0.0);
  CHECK((p1.v() - p2.v()).cwiseAbs().maxCoeff() == 0.0);
  CHECK((p1.rho() - p2.rho()).cwiseAbs().maxCoeff() == 0.0);
  CHECK(p1.v().cwiseAbs().maxCoeff() > 0.1);  // it really flowed
}

TEST_CASE("The hook sees the current accelerations and a_ext acts over the whole step") {
  auto fluid = small_dam_break(0.04);
  for (int s = 0; s < 20; ++s) fluid.step_adaptive();
  const double dt = fluid.stable_dt();
  const Index n = fluid.particles().size();
  std::vector<V> predicted(static_cast<std::size_t>(n));
  int calls = 0;
  fluid.step(dt, [&](auto& f, double hdt) {
    ++calls;
    CHECK(hdt == dt);
    auto& p = f.particles();
    for (Index i = 0; i < p.size(); ++i) p.a_ext().col(i) = V(0.5, 3.0);  // a push up and to the right
    for (Index i = 0; i < p.size(); ++i) predicted[static_cast<std::size_t>(p.id()[i])] = f.predicted_position(i, hdt);
  });
  CHECK(calls == 1);
  const auto& p = fluid.particles();
  double worst = 0;
  for (Index i = 0; i < n; ++i) worst = std::max(worst, (p.x().col(i) - predicted[static_cast<std::size_t>(p.id()[i])]).norm());
  CHECK(worst < 1e-14);
  // a_ext belongs to the hook: the fluid neither resets nor loses it (it follows reorders).
  CHECK((p.a_ext().colwise() - V(0.5, 3.0)).cwiseAbs().maxCoeff() == 0.0);
  // Without a hook a_ext stays zero in a fresh fluid.
  auto plain = small_dam_break(0.04);
  plain.step(dt);
  CHECK(plain.particles().a_ext().cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("Bad input is rejected before any work") {
  const double dx = 0.05;
  const Tait eos{.rho0 = 1000, .c0 = 30};
  auto block = [&] { return water_block(Box<S>{V(0, 0), V(0.5, 0.5)}, dx, eos, g); };
  const FluidParams<S> ok{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g), .tank = {.box = Box<S>{V(0, 0), V(1, 1)}}};
  auto message = [](auto&& make) -> std::string {
    try {
      make();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "no exception";
  };
  CHECK(message([&] { Fluid<S>(block(), ok, Tait{.rho0 = -1, .c0 = 30}); }) ==
        "sphfem::sph::Tait: rho0 must be finite and > 0 (got -1)");
  CHECK(message([&] { Fluid<S>(block(), ok, Tait{.rho0 = 1000, .c0 = 0}); }) ==
        "sphfem::sph::Tait: c0 must be finite and > 0 (got 0)");
  auto bad_h = ok;
  bad_h.h = 0;
  CHECK(message([&] { Fluid<S>(block(), bad_h, eos); }) == "sphfem::sph::Fluid: h must be finite and > 0 (got 0)");
  auto bad_dx = ok;
  bad_dx.dx = -0.01;
  CHECK(message([&] { Fluid<S>(block(), bad_dx, eos); }) == "sphfem::sph::Fluid: dx must be finite and > 0 (got -0.01)");
  CHECK(message([&] { Fluid<S>(Particles<S>{}, ok, eos); }).find("particles must be non-empty") != std::string::npos);
  auto outside = block();
  outside.x().col(7) = V(1.5, 0.2);
  CHECK(message([&] { Fluid<S>(std::move(outside), ok, eos); }) ==
        "sphfem::sph::Fluid: position of particle 7 must lie inside the tank (got 1.5 0.2)");
  CHECK(message([&] { (void)water_block(Box<S>{V(0, 0), V(1, 1)}, 0.0, eos, g); }) ==
        "sphfem::sph::append_water_block: dx must be finite and > 0 (got 0)");
  CHECK(message([&] { Fluid<S>(block(), ok, eos, Monaghan{.alpha = -1}); }).find("alpha must be") != std::string::npos);
  CHECK(message([&] { Fluid<S>(block(), ok, eos, Monaghan{}, XSPH{.eps = 2}); }).find("eps must lie in [0, 1]") !=
        std::string::npos);
  Fluid<S> fine(block(), ok, eos);
  CHECK_THROWS_AS(fine.step(-1e-4), std::invalid_argument);
  CHECK_THROWS_AS(fine.step(std::nan("")), std::invalid_argument);
}

TEST_CASE("A blow-up stops the run naming the step, the time and the particle") {
  auto fluid = small_dam_break(0.04);
  fluid.step(1e-4);
  fluid.step(1e-4);
  std::string what;
  try {
    fluid.step(1e-4, [](auto& f, double) {
      auto& p = f.particles();
      for (Index i = 0; i < p.size(); ++i)
        if (p.id()[i] == 17) p.a_ext()(1, i) = std::nan("");
    });
  } catch (const std::runtime_error& e) {
    what = e.what();
  }
  MESSAGE(what);
  CHECK(what.find("sphfem::sph::Fluid: step 3, t = 0.0003 s") == 0);
  CHECK(what.find("particle id 17") != std::string::npos);
  // A negative density (e.g. from a far too large step) is caught the same way.
  auto violent = small_dam_break(0.04);
  CHECK_THROWS_AS(
      [&] {
        for (int s = 0; s < 50; ++s) violent.step(0.05);
      }(),
      std::runtime_error);
}

TEST_CASE("Probes read hydrostatic pressure, the front and the water height") {
  const double dx = 0.02;
  const Tait eos{.rho0 = 1000, .c0 = 30};
  const auto block = water_block(Box<S>{V(0, 0), V(0.6, 0.4)}, dx, eos, g);
  const Probes<S, CubicSpline<S>> probes(block, 1.33 * dx);
  // Inside the water, SPH interpolation gives the hydrostatic pressure.
  for (double y : {0.1, 0.2, 0.3}) CHECK(probes.pressure_at(V(0.3, y)) == doctest::Approx(1000 * g * (0.4 - y)).epsilon(1e-3));
  // A transducer on the side wall (x = 0) reads the Shepard average of the nearby particles.
  CHECK(probes.pressure_at(V(0, 0.2)) == doctest::Approx(1000 * g * 0.2).epsilon(0.01));
  CHECK(probes.pressure_at(V(3, 3)) == 0.0);  // no neighbour: 0, not NaN
  CHECK(probes.surge_front(0, 2 * dx) == doctest::Approx(0.6 - dx / 2));
  CHECK(probes.water_height_at(V(0.3, 0), dx) == doctest::Approx(0.4 - dx / 2));
  CHECK(std::isinf(probes.water_height_at(V(2, 0), dx)));
  // The probes equal a brute-force scan.
  double front = -1;
  for (Index i = 0; i < block.size(); ++i)
    if (block.x()(1, i) < 0.03) front = std::max(front, block.x()(0, i));
  CHECK(probes.surge_front(0, 0.03) == front);
}

TEST_CASE("Frames are written at the requested rate with a ParaView series listing them") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "sphfem_sph_frames_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  CHECK_THROWS_WITH_AS(FrameWriter(dir, "p", -1.0), "sphfem::sph::FrameWriter: frames_per_second must be finite and >= 0 (got -1)",
                       std::invalid_argument);
  auto fluid = small_dam_break(0.04);
  FrameWriter frames(dir, "particles", 1000.0);  // one frame per ms
  int written = 0;
  while (fluid.time() < 0.0045) {
    written += frames.maybe_write(fluid) ? 1 : 0;
    fluid.step(1e-4);
  }
  CHECK(written == 5);  // t = 0, 1, 2, 3, 4 ms
  CHECK(frames.frames() == 5);
  for (int k = 0; k < 5; ++k) CHECK(fs::file_size(dir / ("particles_0000" + std::to_string(k) + ".vtu")) > 0);
  std::ifstream pvd(dir / "particles.pvd");
  const std::string text((std::istreambuf_iterator<char>(pvd)), std::istreambuf_iterator<char>());
  std::size_t count = 0;
  for (std::size_t at = text.find("<DataSet"); at != std::string::npos; at = text.find("<DataSet", at + 1)) ++count;
  CHECK(count == 5);
  CHECK(text.find("particles_00004.vtu") != std::string::npos);
  FrameWriter none(dir, "none", 0.0);
  CHECK_FALSE(none.maybe_write(fluid));
  CHECK_FALSE(fs::exists(dir / "none.pvd"));
  fs::remove_all(dir);
}
