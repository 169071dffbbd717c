// Every rule of sphfem::scenes::validate (include/sphfem/scenes/scene.hpp) refuses
// a scene that breaks it, with the JSON path, the rule and the value. The rules
// that tests/scenes/scene_json.cpp already reaches through JSON are not repeated;
// the enum rules are reachable only from C++ (the JSON reader names the known
// strings), so they are set here by value.
#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <sphfem/scenes/scene.hpp>

namespace sc = sphfem::scenes;

namespace {

// A valid scene with one plate damped on two modes (so the zeta rules apply).
sc::Scene base() {
  sc::Scene s;
  s.plates.push_back(sc::Plate{});
  s.plates[0].damping = {.type = sc::DampingType::zeta, .zeta = 0.1};
  return s;
}

// Message of validate() on the base scene changed by `edit` ("valid" when it passes).
std::string refusal(const std::function<void(sc::Scene&)>& edit) {
  sc::Scene s = base();
  edit(s);
  try {
    sc::validate(s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "valid";
}

constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();
const std::string w = "sphfem::scene: ";

}  // namespace

TEST_CASE("The base scene of these tests is valid") { CHECK(refusal([](sc::Scene&) {}) == "valid"); }

TEST_CASE("Tank, spacing, gravity and water blocks: each rule refuses") {
  CHECK(refusal([](sc::Scene& s) { s.tank.height = 0; }) == w + "/tank/height must be finite and > 0 (got 0)");
  CHECK(refusal([](sc::Scene& s) { s.dx = 0.7; }) == w + "/dx must be smaller than the tank (0.6 m) (got 0.7)");
  CHECK(refusal([](sc::Scene& s) { s.gravity[0] = not_a_number; }) == w + "/gravity/0 must be finite (got nan)");
  CHECK(refusal([](sc::Scene& s) { s.gravity[1] = INFINITY; }) == w + "/gravity/1 must be finite (got inf)");
  CHECK(refusal([](sc::Scene& s) { s.water[0].x0 = not_a_number; }) == w + "/water/0/x0 must be finite (got nan)");
  CHECK(refusal([](sc::Scene& s) { s.water[0].y0 = not_a_number; }) == w + "/water/0/y0 must be finite (got nan)");
  CHECK(refusal([](sc::Scene& s) { s.water[0].width = -1; }) == w + "/water/0/width must be finite and > 0 (got -1)");
  CHECK(refusal([](sc::Scene& s) { s.water[0].width = 0.001; }) == w + "/water/0/width must be >= dx = 0.002 m (got 0.001)");
  CHECK(refusal([](sc::Scene& s) { s.water[0].height = 0.0015; }) ==
        w + "/water/0/height must be >= dx = 0.002 m (got 0.0015)");
  // A block exactly dx wide is allowed (round-off of decimal inputs).
  CHECK(refusal([](sc::Scene& s) { s.water[0].width = 0.002; }) == "valid");
}

TEST_CASE("Plates: shape, overlap, material, damping, element, plane and divisions: each rule refuses") {
  CHECK(refusal([](sc::Scene& s) { s.plates[0].shape.x0 = not_a_number; }) == w + "/plates/0/x0 must be finite (got nan)");
  CHECK(refusal([](sc::Scene& s) { s.plates[0].shape.y0 = not_a_number; }) == w + "/plates/0/y0 must be finite (got nan)");
  CHECK(refusal([](sc::Scene& s) { s.plates[0].shape.width = 0; }) == w + "/plates/0/width must be finite and > 0 (got 0)");
  CHECK(refusal([](sc::Scene& s) { s.plates[0].shape.height = -0.1; }) ==
        w + "/plates/0/height must be finite and > 0 (got -0.1)");
  CHECK(refusal([](sc::Scene& s) { s.plates.push_back(s.plates[0]); }) ==
        w + "/plates/1 must not overlap /plates/0 (x [0.395, 0.405], y [0, 0.1]) (got x [0.395, 0.405], y [0, 0.1])");
  CHECK(refusal([](sc::Scene& s) {  // touching side by side is fine
          s.plates.push_back(s.plates[0]);
          s.plates[1].shape.x0 = 0.405;
        }) == "valid");
  CHECK(refusal([](sc::Scene& s) { s.plates[0].material.rho = 0; }) ==
        w + "/plates/0/material/rho must be finite and > 0 (got 0)");
  CHECK(refusal([](sc::Scene& s) { s.plates[0].material.nu = -1; }) == w + "/plates/0/material/nu must be in (-1, 0.5) (got -1)");
  CHECK(refusal([](sc::Scene& s) { s.plates[0].damping.type = static_cast<sc::DampingType>(9); }) ==
        w + "/plates/0/damping/type must be a known value (got 9)");
  CHECK(refusal([](sc::Scene& s) { s.plates[0].damping.zeta = -0.1; }) == w + "/plates/0/damping/zeta must be in [0, 1] (got -0.1)");
  CHECK(refusal([](sc::Scene& s) { s.plates[0].damping.mode_i = 0; }) == w + "/plates/0/damping/modes/0 must be >= 1 (got 0)");
  CHECK(refusal([](sc::Scene& s) { s.plates[0].damping.mode_j = 0; }) ==
        w + "/plates/0/damping/modes/1 must be >= 1 and differ from the first mode 1 (got 0)");
  CHECK(refusal([](sc::Scene& s) { s.plates[0].damping = {.type = sc::DampingType::rayleigh, .alpha0 = -1}; }) ==
        w + "/plates/0/damping/alpha0 must be finite and >= 0 (got -1)");
  CHECK(refusal([](sc::Scene& s) { s.plates[0].damping = {.type = sc::DampingType::rayleigh, .alpha1 = -1e-3}; }) ==
        w + "/plates/0/damping/alpha1 must be finite and >= 0 (got -0.001)");
  // The mode rules belong to the zeta form only.
  CHECK(refusal([](sc::Scene& s) { s.plates[0].damping = {.type = sc::DampingType::rayleigh, .mode_i = 0}; }) == "valid");
  CHECK(refusal([](sc::Scene& s) { s.plates[0].element = static_cast<sc::ElementType>(9); }) ==
        w + "/plates/0/element must be a known value (got 9)");
  CHECK(refusal([](sc::Scene& s) { s.plates[0].plane = static_cast<sc::PlaneModel>(9); }) ==
        w + "/plates/0/plane must be a known value (got 9)");
  CHECK(refusal([](sc::Scene& s) {
          s.plates[0].element = sc::ElementType::q4_eas_neo_hookean;
          s.plates[0].plane = sc::PlaneModel::stress;
        }) == w + "/plates/0/plane must be \"strain\" for the element \"q4_eas_neo_hookean\" (its law is plane strain) (got stress)");
  CHECK(refusal([](sc::Scene& s) { s.plates[0].nx = 0; }) == w + "/plates/0/divisions/0 must be in [1, 100000] (got 0)");
  CHECK(refusal([](sc::Scene& s) { s.plates[0].ny = 100001; }) ==
        w + "/plates/0/divisions/1 must be in [1, 100000] (got 100001)");
}

TEST_CASE("Fluid numerics: kernel, equation of state, viscosity, XSPH, delta-SPH and integrator: each rule refuses") {
  CHECK(refusal([](sc::Scene& s) { s.numerics.kernel = static_cast<sc::KernelType>(9); }) ==
        w + "/numerics/kernel must be a known value (got 9)");
  CHECK(refusal([](sc::Scene& s) { s.numerics.eos.type = static_cast<sc::EosType>(9); }) ==
        w + "/numerics/eos/type must be a known value (got 9)");
  CHECK(refusal([](sc::Scene& s) { s.numerics.eos.rho0 = 0; }) == w + "/numerics/eos/rho0 must be finite and > 0 (got 0)");
  CHECK(refusal([](sc::Scene& s) { s.numerics.eos.gamma = 11; }) == w + "/numerics/eos/gamma must be in [1, 10] (got 11)");
  CHECK(refusal([](sc::Scene& s) {  // γ belongs to Tait only
          s.numerics.eos.type = sc::EosType::linear;
          s.numerics.eos.gamma = 11;
        }) == "valid");
  CHECK(refusal([](sc::Scene& s) { s.numerics.eos.c0 = -1.0; }) == w + "/numerics/eos/c0 must be finite and > 0 (got -1)");
  CHECK(refusal([](sc::Scene& s) { s.gravity = {0, 0}; }) ==
        w + "/numerics/eos/c0 must be given when gravity is zero (auto uses 10 sqrt(2 g H)) (got \"auto\")");
  CHECK(refusal([](sc::Scene& s) {
          s.gravity = {0, 0};
          s.numerics.eos.c0 = 20.0;
        }) == "valid");
  CHECK(refusal([](sc::Scene& s) { s.numerics.alpha = -1; }) == w + "/numerics/viscosity/alpha must be finite and >= 0 (got -1)");
  CHECK(refusal([](sc::Scene& s) { s.numerics.beta = not_a_number; }) == w + "/numerics/viscosity/beta must be finite and >= 0 (got nan)");
  CHECK(refusal([](sc::Scene& s) { s.numerics.xsph_eps = 1.5; }) == w + "/numerics/xsph_eps must be in [0, 1] (got 1.5)");
  CHECK(refusal([](sc::Scene& s) { s.numerics.delta = -0.1; }) == w + "/numerics/delta must be in [0, 1] (got -0.1)");
  CHECK(refusal([](sc::Scene& s) { s.numerics.fluid_integrator = static_cast<sc::FluidIntegrator>(9); }) ==
        w + "/numerics/fluid_integrator must be a known value (got 9)");
  CHECK(refusal([](sc::Scene& s) { s.numerics.wall_model = static_cast<sc::WallModelType>(5); }) ==
        w + "/numerics/wall_model must be a known value (got 5)");
}

TEST_CASE("Structure scheme, time step and end time: each rule refuses") {
  CHECK(refusal([](sc::Scene& s) { s.numerics.structure.type = static_cast<sc::StructureIntegrator>(9); }) ==
        w + "/numerics/structure/type must be a known value (got 9)");
  CHECK(refusal([](sc::Scene& s) { s.numerics.structure.gamma = 0.4; }) ==
        w + "/numerics/structure/gamma must be in [0.5, 1] (got 0.4)");
  CHECK(refusal([](sc::Scene& s) { s.numerics.structure.beta = 0; }) ==
        w + "/numerics/structure/beta must be in (0, 0.5] (got 0)");
  CHECK(refusal([](sc::Scene& s) { s.numerics.structure.beta = 0.6; }) ==
        w + "/numerics/structure/beta must be in (0, 0.5] (got 0.6)");
  CHECK(refusal([](sc::Scene& s) { s.numerics.structure.substeps = 0; }) ==
        w + "/numerics/structure/substeps must be in [1, 1000] (got 0)");
  CHECK(refusal([](sc::Scene& s) { s.numerics.structure.substeps = 1001; }) ==
        w + "/numerics/structure/substeps must be in [1, 1000] (got 1001)");
  CHECK(refusal([](sc::Scene& s) { s.numerics.dt = 0.0; }) == w + "/numerics/dt must be finite and > 0 (got 0)");
  CHECK(refusal([](sc::Scene& s) { s.numerics.dt = 2.0; }) == w + "/numerics/dt must be <= end_time = 1 s (got 2)");
  CHECK(refusal([](sc::Scene& s) {
          s.numerics.dt.reset();
          s.numerics.end_time = 0;
        }) == w + "/numerics/end_time must be finite and > 0 (got 0)");
}

TEST_CASE("Coupling, probes, output and quick settings: each rule refuses") {
  CHECK(refusal([](sc::Scene& s) { s.coupling.type = static_cast<sc::CouplingType>(9); }) ==
        w + "/coupling/type must be a known value (got 9)");
  CHECK(refusal([](sc::Scene& s) { s.coupling.radius_over_dx = 0; }) == w + "/coupling/radius_over_dx must be in (0, 2] (got 0)");
  CHECK(refusal([](sc::Scene& s) { s.coupling.radius_over_dx = 2.5; }) ==
        w + "/coupling/radius_over_dx must be in (0, 2] (got 2.5)");
  CHECK(refusal([](sc::Scene& s) { s.coupling.max_iterations = 0; }) ==
        w + "/coupling/max_iterations must be in [1, 1000] (got 0)");
  CHECK(refusal([](sc::Scene& s) { s.probes.pressure = {{0.4, -0.01}}; }) ==
        w + "/probes/pressure/0 must lie inside the tank x [0, 0.8], y [0, 0.6] (got [0.4, -0.01])");
  CHECK(refusal([](sc::Scene& s) { s.probes.water_gauges = {0.2, 0.9}; }) ==
        w + "/probes/water_gauges/1 must be in [0, 0.8] (got 0.9)");
  CHECK(refusal([](sc::Scene& s) { s.probes.rate_hz = 0; }) == w + "/probes/rate_hz must be finite and > 0 (got 0)");
  CHECK(refusal([](sc::Scene& s) { s.output.frames_per_second = -1; }) ==
        w + "/output/frames_per_second must be finite and >= 0 (got -1)");
  CHECK(refusal([](sc::Scene& s) { s.output.fluid_folder = ""; }) ==
        w + "/output/fluid_folder must be a non-empty relative folder name without '..' (got )");
  CHECK(refusal([](sc::Scene& s) { s.output.structure_folder = "/tmp/out"; }) ==
        w + "/output/structure_folder must be a non-empty relative folder name without '..' (got /tmp/out)");
  CHECK(refusal([](sc::Scene& s) { s.output.structure_folder = "frames/../../up"; }) ==
        w + "/output/structure_folder must be a non-empty relative folder name without '..' (got frames/../../up)");
  CHECK(refusal([](sc::Scene& s) { s.output.structure_folder = "fluid"; }) ==
        w + "/output/structure_folder must differ from /output/fluid_folder (got fluid)");
  CHECK(refusal([](sc::Scene& s) { s.quick.dx = 0.0; }) == w + "/quick/dx must be finite and > 0 (got 0)");
  CHECK(refusal([](sc::Scene& s) { s.quick.end_time = -1; }) == w + "/quick/end_time must be finite and > 0 (got -1)");
}

TEST_CASE("quick_version validates what it makes") {
  // 2.5 dx = 0.7 m is not smaller than the 0.6 m tank.
  sc::Scene s = base();
  s.dx = 0.28;
  s.water[0] = {.x0 = 0, .y0 = 0, .width = 0.3, .height = 0.3};
  s.plates.clear();
  CHECK_NOTHROW(sc::validate(s));
  CHECK_THROWS_WITH_AS((void)sc::quick_version(s), "sphfem::scene: /dx must be smaller than the tank (0.6 m) (got 0.7)",
                       std::invalid_argument);
}

TEST_CASE("Solids: simple, inside the tank, apart, clear of plates, water around them on the lattice: each rule refuses") {
  using P = std::vector<sc::Point>;
  const P step{{0.25, 0.0}, {0.3, 0.0}, {0.3, 0.05}, {0.25, 0.05}};
  const auto with_solids = [](std::vector<P> solids) {
    return [solids](sc::Scene& s) {
      for (const P& v : solids) s.solids.push_back({v});
    };
  };
  CHECK(refusal(with_solids({step})) == "valid");
  CHECK(refusal(with_solids({{{0.25, 0.0}, {0.3, 0.0}}})) == w + "/solids/0/vertices must have >= 3 vertices (got 2)");
  CHECK(refusal(with_solids({{{0.25, 0.0}, {0.35, 0.1}, {0.35, 0.0}, {0.25, 0.05}}})) ==
        w + "/solids/0/vertices must not intersect itself (got edges 0 and 2)");
  CHECK(refusal(with_solids({{{0.25, 0.0}, {0.9, 0.0}, {0.3, 0.05}}})) ==
        w + "/solids/0/vertices/1 must lie inside the tank x [0, 0.8], y [0, 0.6] (got (0.9, 0))");
  CHECK(refusal(with_solids({{{0.25, 0.0}, {not_a_number, 0.0}, {0.3, 0.05}}})) ==
        w + "/solids/0/vertices/1/0 must be finite (got nan)");
  CHECK(refusal(with_solids({step, {{0.28, 0.02}, {0.33, 0.02}, {0.33, 0.08}}})) ==
        w + "/solids/1 must not overlap or touch /solids/0 (got an overlap)");
  CHECK(refusal(with_solids({{{0.39, 0.0}, {0.41, 0.0}, {0.41, 0.02}, {0.39, 0.02}}})) ==
        w + "/plates/0 must not overlap the solid /solids/0 (got x [0.395, 0.405], y [0, 0.1])");
  // A solid against the plate's side is fine (touching).
  CHECK(refusal(with_solids({{{0.405, 0.0}, {0.45, 0.0}, {0.45, 0.02}, {0.405, 0.02}}})) == "valid");
  CHECK(refusal(with_solids({{{0.0, 0.0}, {0.25, 0.0}, {0.25, 0.45}, {0.0, 0.45}}})) ==
        w + "/water/0 must not lie wholly inside the solid /solids/0 (got x [0, 0.2], y [0, 0.4])");
  CHECK(refusal([&](sc::Scene& s) {
          with_solids({step})(s);
          s.water[0].x0 = 0.001;
        }) == w + "/water/0/x0 must be a whole number of dx = 0.002 m when the scene has solids (water and solids share "
                  "the tank's lattice) (got 0.001)");
}

TEST_CASE("Solid motions: finite, ascending, one offset per time, kept within the tank's walls: each rule refuses") {
  const auto gate = [](const std::function<void(sc::Solid&)>& edit) {
    return [edit](sc::Scene& s) {
      sc::Solid g{.vertices = {{0.2, 0.0}, {0.21, 0.0}, {0.21, 0.5}, {0.2, 0.5}}, .times = {0.0, 0.1}, .offsets = {{0.0, 0.0}, {0.0, 0.1}}};
      edit(g);
      s.solids.push_back(g);
    };
  };
  // The water block ends at x = 0.2: the gate stands against it, lifted 0.1 m through the open top.
  CHECK(refusal(gate([](sc::Solid&) {})) == "valid");
  CHECK(refusal(gate([](sc::Solid& g) { g.times = {0.0, 0.0}; })) ==
        w + "/solids/0/motion/times/1 must be greater than the time before (got 0)");
  CHECK(refusal(gate([](sc::Solid& g) { g.offsets.pop_back(); })) ==
        w + "/solids/0/motion/offsets must hold one offset per time (got 1 offsets, 2 times)");
  CHECK(refusal(gate([](sc::Solid& g) { g.offsets[1][0] = not_a_number; })) ==
        w + "/solids/0/motion/offsets/1/0 must be finite (got nan)");
  CHECK(refusal(gate([](sc::Solid& g) { g.offsets[1] = {0.0, -0.1}; })) ==
        w + "/solids/0/motion/offsets/1 must keep the solid inside the tank's walls (got a vertex reaches (0.2, -0.1))");
  CHECK(refusal(gate([](sc::Solid& g) { g.omega = -1; })) == w + "/solids/0/motion/omega must be finite and >= 0 (got -1)");
  CHECK(refusal(gate([](sc::Solid& g) {
          g.times.clear(), g.offsets.clear();
          g.amplitude = {0.7, 0.0};
          g.omega = 1;
        })) == w + "/solids/0/motion/amplitude must keep the solid inside the tank's walls (got a vertex reaches (-0.5, 0))");
}

TEST_CASE("Wall conditions, periodic x and the laminar viscosity: each rule refuses") {
  CHECK(refusal([](sc::Scene& s) { s.tank.no_slip.top = true; }) ==
        w + "/tank/no_slip must list solid walls only (\"top\" is not in /tank/walls) (got top)");
  CHECK(refusal([](sc::Scene& s) { s.tank.no_slip.bottom = true; }) == "valid");
  CHECK(refusal([](sc::Scene& s) { s.tank.wall_speed[0] = 0.1; }) ==
        w + "/tank/wall_speed/bottom must be 0 unless the wall is in /tank/no_slip (only a no-slip wall drags the fluid) (got 0.1)");
  CHECK(refusal([](sc::Scene& s) {
          s.tank.no_slip.bottom = true;
          s.tank.wall_speed[0] = not_a_number;
        }) == w + "/tank/wall_speed/bottom must be finite (got nan)");
  CHECK(refusal([](sc::Scene& s) { s.tank.periodic_x = true; }) ==
        w + "/tank/periodic_x must be false while /tank/walls lists \"left\" or \"right\" (got true)");
  CHECK(refusal([](sc::Scene& s) {
          s.tank.walls.left = s.tank.walls.right = false;
          s.tank.periodic_x = true;
        }) == w + "/plates must be empty with /tank/periodic_x (the contact does not see across the ends) (got 1 plates)");
  CHECK(refusal([](sc::Scene& s) {
          s.tank.walls.left = s.tank.walls.right = false;
          s.tank.periodic_x = true;
          s.plates.clear();
        }) == "valid");
  CHECK(refusal([](sc::Scene& s) { s.numerics.viscosity = static_cast<sc::ViscosityModel>(7); }) ==
        w + "/numerics/viscosity/model must be a known value (got 7)");
  CHECK(refusal([](sc::Scene& s) {
          s.numerics.viscosity = sc::ViscosityModel::laminar;
          s.numerics.nu = 0;
        }) == w + "/numerics/viscosity/nu must be finite and > 0 (got 0)");
  // ν belongs to the laminar model only.
  CHECK(refusal([](sc::Scene& s) { s.numerics.nu = -1; }) == "valid");
}

TEST_CASE("Plate clamps: a clamped side must lie on a solid wall of the tank or on a rigid solid at rest") {
  using P = sc::Point;
  // The plate 10 mm x 0.1 m at x = 0.395 hanging from a rigid lintel whose underside is at y = 0.3.
  const auto hanging = [](sc::Scene& s) {
    s.plates[0].shape.y0 = 0.2;
    s.plates[0].clamped = {.top = true};
    s.solids.push_back({std::vector<P>{{0.35, 0.3}, {0.45, 0.3}, {0.45, 0.4}, {0.35, 0.4}}});
  };
  CHECK(refusal(hanging) == "valid");
  // The same plate with nothing above it.
  CHECK(refusal([&](sc::Scene& s) {
          hanging(s);
          s.solids.clear();
        }) == w + "/plates/0/clamped must name sides that lie on a solid wall of the tank or on a rigid solid at rest "
                  "(a clamp needs something to hold it) (got \"top\" from (0.395, 0.3) to (0.405, 0.3))");
  // A lintel shorter than the plate's top side holds part of it only.
  CHECK(refusal([&](sc::Scene& s) {
          hanging(s);
          s.solids[0].vertices = {{0.35, 0.3}, {0.4, 0.3}, {0.4, 0.4}, {0.35, 0.4}};
        }).find("/plates/0/clamped must name sides that lie on") != std::string::npos);
  // A lintel that moves cannot hold a clamp.
  CHECK(refusal([&](sc::Scene& s) {
          hanging(s);
          s.solids[0].times = {0.0, 1.0};
          s.solids[0].offsets = {{0.0, 0.0}, {0.0, 0.01}};
        }).find("/plates/0/clamped must name sides that lie on") != std::string::npos);
  // A plate clamped at its base in mid-water, and one clamped to a wall the tank does not have.
  CHECK(refusal([](sc::Scene& s) { s.plates[0].shape.y0 = 0.05; }).find("(got \"bottom\" from (0.395, 0.05)") != std::string::npos);
  CHECK(refusal([](sc::Scene& s) { s.tank.walls.bottom = false; }).find("/plates/0/clamped must name") != std::string::npos);
  // A plate clamped to the right wall, and one standing on a step.
  CHECK(refusal([](sc::Scene& s) {
          s.plates[0].shape = {.x0 = 0.7, .y0 = 0.2, .width = 0.1, .height = 0.01};
          s.plates[0].clamped = {.right = true};
        }) == "valid");
  CHECK(refusal([](sc::Scene& s) {
          s.plates[0].shape.y0 = 0.05;
          s.solids.push_back({std::vector<P>{{0.3, 0.0}, {0.5, 0.0}, {0.5, 0.05}, {0.3, 0.05}}});
        }) == "valid");
  // Plates of different elements and of different materials share one structure.
  CHECK(refusal([](sc::Scene& s) {
          s.plates.push_back(s.plates[0]);
          s.plates[1].shape.x0 = 0.6;
          s.plates[1].element = sc::ElementType::q4;
        }) == "valid");
  CHECK(refusal([](sc::Scene& s) {
          s.plates.push_back(s.plates[0]);
          s.plates[1].shape.x0 = 0.6;
          s.plates[1].material.E = 2e7;
          s.plates[1].damping = {};
          s.plates[1].plane = sc::PlaneModel::stress;
        }) == "valid");
}

TEST_CASE("Tank motion: finite amplitude and phase, omega finite and >= 0") {
  CHECK(refusal([](sc::Scene& s) { s.tank.motion_amplitude[0] = not_a_number; }) ==
        w + "/tank/motion/amplitude/0 must be finite (got nan)");
  CHECK(refusal([](sc::Scene& s) { s.tank.motion_omega = -1; }) == w + "/tank/motion/omega must be finite and >= 0 (got -1)");
  CHECK(refusal([](sc::Scene& s) { s.tank.motion_phase = INFINITY; }) == w + "/tank/motion/phase must be finite (got inf)");
  CHECK(refusal([](sc::Scene& s) {
          s.tank.motion_amplitude = {0.01, 0.0};
          s.tank.motion_omega = 5;
        }) == "valid");
}
