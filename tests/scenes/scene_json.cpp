// The JSON scene format of sphfem-run (examples/sphfem-run/scene_json.hpp):
// good scenes round-trip, bad ones fail with the JSON path of the mistake.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sphfem/scenes/build.hpp>

#include "../../examples/sphfem-run/scene_json.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
namespace sc = sphfem::scenes;

namespace {

const fs::path scenes_dir = fs::path(SPHFEM_SOURCE_DIR) / "examples" / "scenes";

json paper_json() {
  std::ifstream is(scenes_dir / "plate_10mm_damped.json");
  return json::parse(is);
}

// Message of the std::invalid_argument that parse_scene throws for `j`.
std::string error_of(const json& j) {
  try {
    (void)sc::parse_scene(j);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

json with(json j, const char* pointer, json value) {
  j[json::json_pointer(pointer)] = std::move(value);
  return j;
}

json without(json j, const char* pointer) {
  const json::json_pointer p(pointer);
  j[p.parent_pointer()].erase(p.back());
  return j;
}

}  // namespace

TEST_CASE("the paper's 10 mm damped scene reads into the values of Table 1 and the chosen geometry") {
  const sc::Scene s = sc::load_scene(scenes_dir / "plate_10mm_damped.json");
  CHECK(s.name == "plate_10mm_damped");
  CHECK(s.tank.width == 0.8);
  CHECK(s.tank.height == 0.6);
  CHECK(s.tank.walls == sc::Edges{.bottom = true, .right = true, .top = false, .left = true});
  REQUIRE(s.water.size() == 1);
  // 100 × 200 = 20 000 particles at dx = 2 mm.
  CHECK(std::lround(s.water[0].width / s.dx) * std::lround(s.water[0].height / s.dx) == 20000);
  REQUIRE(s.plates.size() == 1);
  const sc::Plate& p = s.plates[0];
  CHECK(p.shape.x0 == doctest::Approx(0.395).epsilon(1e-12));  // base form: centred at x = 0.4
  CHECK(p.shape.width == 0.01);
  CHECK(p.shape.height == 0.1);
  CHECK(p.clamped == sc::Edges{.bottom = true});
  CHECK(p.material == sc::Material{.E = 5e6, .nu = 0.45, .rho = 1300});
  CHECK(p.damping.type == sc::DampingType::zeta);
  CHECK(p.damping.zeta == 0.12);
  CHECK(p.damping.mode_i == 1);
  CHECK(p.damping.mode_j == 2);
  CHECK(p.element == sc::ElementType::q4_eas);
  CHECK(p.nx == 4);
  CHECK(p.ny == 30);
  CHECK(s.numerics.structure.type == sc::StructureIntegrator::wilson);
  CHECK(s.numerics.structure.theta == 1.42);
  REQUIRE(s.numerics.dt.has_value());
  CHECK(*s.numerics.dt == 2e-5);
  CHECK(!s.numerics.eos.c0.has_value());
  CHECK(sc::sound_speed(s) == doctest::Approx(10.0 * std::sqrt(2.0 * 9.81 * 0.4)));
  REQUIRE(s.probes.pressure.size() == 20);
  CHECK(s.probes.pressure.front() == sc::Point{0.8, 0.02});
  CHECK(s.probes.pressure.back() == sc::Point{0.8, 0.4});
  CHECK(s.probes.plate_tip);
  const sc::Scene q = sc::quick_version(s);
  CHECK(q.dx == 0.005);
  CHECK(q.numerics.end_time == 0.3);
}

TEST_CASE("every shipped scene loads, validates and round-trips through to_json") {
  int n = 0;
  for (const auto& e : fs::directory_iterator(scenes_dir)) {
    if (e.path().extension() != ".json") continue;
    ++n;
    INFO(e.path().string());
    const sc::Scene s = sc::load_scene(e.path());
    CHECK(s.name == e.path().stem().string());
    const json j = sc::to_json(s);
    const sc::Scene back = sc::parse_scene(j);
    CHECK(back == s);
    CHECK(sc::to_json(back) == j);
  }
  CHECK(n == 18);
}

TEST_CASE("the six paper scenes differ only in the plate of Table 1 and its damping") {
  struct Row { const char* file; double t, E, rho, zeta; sphfem::Index nx; };
  const Row rows[] = {{"plate_05mm_damped", 0.005, 20e6, 1250, 0.25, 2}, {"plate_05mm_undamped", 0.005, 20e6, 1250, 0, 2},
                      {"plate_10mm_damped", 0.010, 5e6, 1300, 0.12, 4},  {"plate_10mm_undamped", 0.010, 5e6, 1300, 0, 4},
                      {"plate_15mm_damped", 0.015, 14e6, 1275, 0.37, 4}, {"plate_15mm_undamped", 0.015, 14e6, 1275, 0, 4}};
  const sc::Scene ref = sc::load_scene(scenes_dir / "plate_10mm_damped.json");
  for (const Row& r : rows) {
    INFO(r.file);
    sc::Scene s = sc::load_scene(scenes_dir / (std::string(r.file) + ".json"));
    const sc::Plate& p = s.plates.at(0);
    CHECK(p.shape.width == doctest::Approx(r.t).epsilon(1e-12));
    CHECK(p.shape.x0 + 0.5 * p.shape.width == doctest::Approx(0.4).epsilon(1e-12));
    CHECK(p.material.E == r.E);
    CHECK(p.material.rho == r.rho);
    CHECK(p.material.nu == 0.45);
    CHECK(p.nx == r.nx);
    CHECK(p.ny == 30);
    CHECK(p.plane == sc::PlaneModel::strain);
    if (r.zeta > 0) {
      CHECK(p.damping.type == sc::DampingType::zeta);
      CHECK(p.damping.zeta == r.zeta);
    } else {
      CHECK(p.damping.type == sc::DampingType::none);
    }
    // Everything but the plate, the name and the description is the same scene.
    s.plates = ref.plates;
    s.name = ref.name;
    s.description = ref.description;
    CHECK(s == ref);
  }
}

TEST_CASE("a plate clamped at both ends (Fourey et al.) is expressible") {
  const sc::Scene s = sc::load_scene(scenes_dir / "fourey_hydrostatic_plate.json");
  REQUIRE(s.plates.size() == 1);
  CHECK(s.plates[0].clamped == sc::Edges{.right = true, .left = true});
  CHECK(s.plates[0].material.E == 67.5e9);
  CHECK(s.water[0].y0 == s.plates[0].shape.y1());  // water rests on the plate: touching is not overlap
}

TEST_CASE("missing required keys are named by their JSON path") {
  const json j = paper_json();
  CHECK(error_of(without(j, "/tank")) ==
        R"(sphfem::scene: /tank must be given (an object {"width", "height"}) (got nothing))");
  CHECK(error_of(without(j, "/dx")) ==
        "sphfem::scene: /dx must be given (a number > 0 in m (the particle spacing)) (got nothing)");
  CHECK(error_of(without(j, "/plates/0/material/E")) ==
        "sphfem::scene: /plates/0/material/E must be given (a number > 0 in Pa) (got nothing)");
  CHECK(error_of(without(j, "/water")).find("sphfem::scene: /water must be given") == 0);
  CHECK(error_of(without(j, "/plates/0/divisions")).find("sphfem::scene: /plates/0/divisions must be given") == 0);
  CHECK(error_of(without(j, "/plates/0/damping/zeta")).find("sphfem::scene: /plates/0/damping/zeta must be given") ==
        0);
  CHECK(error_of(without(j, "/plates/0/thickness")).find("sphfem::scene: /plates/0/thickness must be given") == 0);
}

TEST_CASE("wrong types are rejected with the path and the offending value") {
  const json j = paper_json();
  CHECK(error_of(with(j, "/plates/0/material/E", "abc")) ==
        R"(sphfem::scene: /plates/0/material/E must be a number > 0 in Pa (got "abc"))");
  CHECK(error_of(with(j, "/tank", json::array({0.8, 0.6}))) ==
        "sphfem::scene: /tank must be an object {...} (got [0.8,0.6])");
  CHECK(error_of(with(j, "/plates/0/divisions/0", 4.5)) ==
        "sphfem::scene: /plates/0/divisions/0 must be an integer >= 1 (got 4.5)");
  CHECK(error_of(with(j, "/probes/plate_tip", 1)) == "sphfem::scene: /probes/plate_tip must be true or false (got 1)");
  CHECK(error_of(with(j, "/probes/pressure/3", json::array({0.8}))) ==
        "sphfem::scene: /probes/pressure/3 must be a point [x, y] of two numbers, m (got [0.8])");
  CHECK(error_of(with(j, "/numerics/dt", "fast")) ==
        R"(sphfem::scene: /numerics/dt must be a number > 0 (s) or "adaptive" (got "fast"))");
  CHECK(error_of(with(j, "/plates/0/element", "q8")) ==
        R"(sphfem::scene: /plates/0/element must be one of "q4", "q4_eas", "q4_eas_neo_hookean" (got "q8"))");
  CHECK(error_of(with(j, "/plates/0/element", "q4_eas_neo_hookean")) == "no error");
  CHECK(error_of(with(with(j, "/plates/0/element", "q4_eas_neo_hookean"), "/plates/0/plane", "stress")) ==
        R"(sphfem::scene: /plates/0/plane must be "strain" for the element "q4_eas_neo_hookean" (its law is plane strain) (got stress))");
  CHECK(error_of(with(j, "/numerics/kernel", "gaussian")) ==
        R"(sphfem::scene: /numerics/kernel must be one of "cubic_spline", "wendland_c2", "quintic", "cubic_spline_tc" (got "gaussian"))");
  CHECK(error_of(with(j, "/numerics/wall_model", "dummy")) ==
        R"(sphfem::scene: /numerics/wall_model must be one of "mirror", "fixed_particles" (got "dummy"))");
  CHECK(error_of(with(j, "/numerics/wall_model", "fixed_particles")) == "no error");
  CHECK(error_of(with(j, "/plates/0/clamped", "bottom")).find("sphfem::scene: /plates/0/clamped must be a list") == 0);
  CHECK(error_of(with(j, "/plates/0/clamped/1", "middle")) ==
        R"(sphfem::scene: /plates/0/clamped/1 must be one of "bottom", "right", "top", "left" (got "middle"))");
  CHECK(error_of(with(j, "/plates/0/clamped/1", "bottom")) ==
        R"(sphfem::scene: /plates/0/clamped/1 must not repeat a side (got "bottom"))");
}

TEST_CASE("the remaining shapes of the reader are refused with path, rule and value") {
  const json j = paper_json();
  CHECK(error_of(with(j, "/name", 5)) == "sphfem::scene: /name must be a string (got 5)");
  CHECK(error_of(with(j, "/plates/0/damping/modes", json::array({1}))) ==
        "sphfem::scene: /plates/0/damping/modes must be two mode numbers [i, j], e.g. [1, 2] (got [1])");
  CHECK(error_of(with(j, "/plates/0/damping/modes/1", 2.5)) ==
        "sphfem::scene: /plates/0/damping/modes/1 must be an integer mode number >= 1 (got 2.5)");
  CHECK(error_of(with(j, "/plates/0/divisions", json::array({4, 30, 2}))) ==
        "sphfem::scene: /plates/0/divisions must be [nx, ny]: two integers >= 1 (got [4,30,2])");
  CHECK(error_of(with(j, "/numerics/eos/c0", "fast")) ==
        R"(sphfem::scene: /numerics/eos/c0 must be a number > 0 (m/s) or "auto" (got "fast"))");
  CHECK(error_of(with(j, "/probes/water_gauges", json::array({0.1, "middle"}))) ==
        R"(sphfem::scene: /probes/water_gauges/1 must be a number in m (got "middle"))");
  CHECK(error_of(with(j, "/gravity", json::array({0.0}))).find("sphfem::scene: /gravity must be ") == 0);
}

TEST_CASE("unknown keys and keys of another variant are rejected") {
  const json j = paper_json();
  json typo = j;
  typo["plates"][0]["materail"] = typo["plates"][0]["material"];
  CHECK(error_of(typo).find("sphfem::scene: /plates/0/materail must be a known key (one of: name, x0, y0, width, "
                            "height, base, thickness, clamped, material, damping, element, divisions, plane) "
                            "(got an unknown key)") == 0);
  CHECK(error_of(with(j, "/numerics/eos/B", 1.0)).find("sphfem::scene: /numerics/eos/B must be a known key") == 0);
  CHECK(error_of(with(j, "/resolution", 0.002)).find("sphfem::scene: /resolution must be a known key") == 0);
  CHECK(error_of(with(j, "/plates/0/damping/alpha0", 0.1)) ==
        R"(sphfem::scene: /plates/0/damping/alpha0 must not be given for damping type "zeta" (got 0.1))");
  CHECK(error_of(with(j, "/plates/0/x0", 0.3)).find("sphfem::scene: /plates/0/x0 must not be given together with "
                                                    "\"base\"") == 0);
  CHECK(error_of(with(j, "/numerics/structure/type", "newmark")) ==
        R"(sphfem::scene: /numerics/structure/theta must not be given for structure type "newmark" (got 1.42))");
  // Keys are JSON-pointer escaped in messages.
  CHECK(error_of(with(j, "/a~1b", 1)).find("sphfem::scene: /a~1b must be a known key") == 0);
}

TEST_CASE("values out of range and impossible geometry are rejected by validate with the path") {
  const json j = paper_json();
  CHECK(error_of(with(j, "/tank/width", -1.0)) == "sphfem::scene: /tank/width must be finite and > 0 (got -1)");
  CHECK(error_of(with(j, "/water/0/height", 0.0)) == "sphfem::scene: /water/0/height must be finite and > 0 (got 0)");
  CHECK(error_of(with(j, "/dx", 0.0)) == "sphfem::scene: /dx must be finite and > 0 (got 0)");
  CHECK(error_of(with(j, "/plates/0/material/E", -5e6)) ==
        "sphfem::scene: /plates/0/material/E must be finite and > 0 (got -5e+06)");
  CHECK(error_of(with(j, "/plates/0/material/nu", 0.5)) ==
        "sphfem::scene: /plates/0/material/nu must be in (-1, 0.5) (got 0.5)");
  CHECK(error_of(with(j, "/plates/0/damping/zeta", 1.5)) ==
        "sphfem::scene: /plates/0/damping/zeta must be in [0, 1] (got 1.5)");
  CHECK(error_of(with(j, "/plates/0/damping/modes", json::array({2, 2}))) ==
        "sphfem::scene: /plates/0/damping/modes/1 must be >= 1 and differ from the first mode 2 (got 2)");
  // Plate outside the tank: centred at x = 0.79, a 10 mm plate reaches 0.795 < 0.8; at 0.8 it sticks out.
  CHECK(error_of(with(j, "/plates/0/base", json::array({0.8, 0.0}))) ==
        "sphfem::scene: /plates/0 must lie inside the tank x [0, 0.8], y [0, 0.6] (got x [0.795, 0.805], y [0, 0.1])");
  CHECK(error_of(with(j, "/plates/0/height", 0.7)).find("sphfem::scene: /plates/0 must lie inside the tank") == 0);
  CHECK(error_of(with(j, "/water/0/width", 0.9)).find("sphfem::scene: /water/0 must lie inside the tank") == 0);
  // Water block overlapping the plate.
  CHECK(error_of(with(j, "/water/0/width", 0.4)) ==
        "sphfem::scene: /water/0 must not overlap the plate /plates/0 (x [0.395, 0.405], y [0, 0.1]) "
        "(got x [0, 0.4], y [0, 0.4])");
  // Two water blocks overlapping each other; a block touching the first is fine.
  json two = j;
  two["water"].push_back({{"x0", 0.1}, {"y0", 0.3}, {"width", 0.05}, {"height", 0.05}});
  CHECK(error_of(two).find("sphfem::scene: /water/1 must not overlap /water/0") == 0);
  two["water"][1] = {{"x0", 0.2}, {"y0", 0.0}, {"width", 0.1}, {"height", 0.05}};
  CHECK(error_of(two) == "no error");
  CHECK(error_of(with(j, "/plates/0/clamped", json::array())) ==
        "sphfem::scene: /plates/0/clamped must name at least one side (bottom, right, top, left) (got [])");
  CHECK(error_of(with(j, "/probes/pressure/0", json::array({0.81, 0.02}))) ==
        "sphfem::scene: /probes/pressure/0 must lie inside the tank x [0, 0.8], y [0, 0.6] (got [0.81, 0.02])");
  // A sensing face sits on a wall, inside the tank along it; its parameters in range.
  CHECK(error_of(with(with(j, "/probes/sensor", json{{"diameter", 0.005}}), "/probes/pressure/0",
                      json::array({0.7, 0.1}))) ==
        "sphfem::scene: /probes/pressure/0 must lie on a solid wall when /probes/sensor/diameter > 0 (a sensing face "
        "sits on a wall) (got [0.7, 0.1])");
  CHECK(error_of(with(with(j, "/probes/sensor", json{{"diameter", 0.005}}), "/probes/pressure/0",
                      json::array({0.8, 0.001}))) ==
        "sphfem::scene: /probes/pressure/0 must keep the sensing face (diameter 0.005 m) inside the tank (got [0.8, "
        "0.001])");
  CHECK(error_of(with(j, "/probes/sensor", json{{"min_support", 1.0}})) ==
        "sphfem::scene: /probes/sensor/min_support must be in [0, 1) (got 1)");
  CHECK(error_of(with(j, "/probes/sensor", json{{"tension", "cut"}})) ==
        "sphfem::scene: /probes/sensor/tension must be one of \"report\", \"clip\" (got \"cut\")");
  CHECK(error_of(with(j, "/probes/sensor", json{{"diameter", 0.005}, {"time_average", true}})) == "no error");
  CHECK(error_of(with(j, "/numerics/h_over_dx", 0.5)) == "sphfem::scene: /numerics/h_over_dx must be in [1, 3] (got 0.5)");
  CHECK(error_of(with(j, "/numerics/structure/theta", 0.9)) ==
        "sphfem::scene: /numerics/structure/theta must be in [1, 2] (got 0.9)");
  CHECK(error_of(with(j, "/numerics/cfl", 0.0)) == "sphfem::scene: /numerics/cfl must be in (0, 1] (got 0)");
  CHECK(error_of(with(j, "/output/fluid_folder", "../x")) ==
        "sphfem::scene: /output/fluid_folder must be a non-empty relative folder name without '..' (got ../x)");
  CHECK(error_of(with(j, "/water", json::array())) == "sphfem::scene: /water must hold at least one block (got [])");
  json no_plate = j;
  no_plate.erase("plates");
  CHECK(error_of(no_plate) == "sphfem::scene: /probes/plate_tip must be false when there is no plate (got true)");
  no_plate["probes"]["plate_tip"] = false;
  CHECK(error_of(no_plate) == "no error");
  // The tank's walls hold the plate only under an integrator that gains no energy at them.
  const json walls = with(j, "/tank/structure_walls", true);
  CHECK(error_of(walls) == "no error");
  CHECK(sc::parse_scene(walls).tank.structure_walls);
  CHECK(error_of(with(walls, "/numerics/structure", json{{"type", "central_difference"}})) ==
        "sphfem::scene: /tank/structure_walls must be false with /numerics/structure/type \"central_difference\" (the "
        "penalty walls need an implicit integrator: Wilson-theta, or Newmark with gamma > 0.5) (got true)");
  CHECK(error_of(with(walls, "/numerics/structure", json{{"type", "newmark"}, {"gamma", 0.5}, {"beta", 0.25}})) ==
        "sphfem::scene: /tank/structure_walls must be false with Newmark gamma = 0.5 (average acceleration gains energy "
        "at the penalty walls: use gamma > 0.5, e.g. 0.6, or Wilson-theta) (got true)");
  CHECK(error_of(with(with(walls, "/numerics/structure", json{{"type", "newmark"}, {"gamma", 0.6}, {"beta", 0.3025}}),
                      "/tank/structure_walls", "yes"))
            .find("sphfem::scene: /tank/structure_walls must be true or false") == 0);
}

TEST_CASE("load_scene rejects unreadable files and broken JSON, and accepts comments") {
  const fs::path d = fs::temp_directory_path() / "sphfem_scene_json_test";
  fs::remove_all(d);
  fs::create_directories(d);
  CHECK_THROWS_WITH_AS((void)sc::load_scene(d / "missing.json"), doctest::Contains("must be a readable JSON file"),
                       std::invalid_argument);
  { std::ofstream(d / "broken.json") << "{\"tank\": {\"width\": 0.8,, }"; }
  CHECK_THROWS_WITH_AS((void)sc::load_scene(d / "broken.json"), doctest::Contains("must be valid JSON"),
                       std::invalid_argument);
  {
    std::ofstream os(d / "commented.json");
    os << "// a scene with comments\n" << paper_json().dump(2) << "\n/* end */\n";
  }
  CHECK(sc::load_scene(d / "commented.json").plates.size() == 1);
  fs::remove_all(d);
}


TEST_CASE("hostile files: deep nesting, a key given twice and numbers beyond a double are refused with the pointer") {
  const fs::path d = fs::temp_directory_path() / "sphfem_scene_json_hostile";
  fs::remove_all(d);
  fs::create_directories(d);
  auto message = [&](const std::string& name, const std::string& text) {
    { std::ofstream(d / name) << text; }
    try {
      (void)sc::load_scene(d / name);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // 200 000 nested arrays: refused at depth 32, before the value is built (printing
  // such a value recursed until the stack overflowed).
  const std::string deep = message("deep.json", "{\"tank\": " + std::string(200000, '[') + std::string(200000, ']') + "}");
  CHECK(deep.find("sphfem::scene: /tank/0/0") == 0);
  CHECK(deep.find("must nest arrays and objects at most 32 deep") != std::string::npos);
  // The shipped scene nests 4 deep and loads.
  CHECK(message("paper.json", paper_json().dump()) == "no error");

  // "dx" twice in one object (the last one used to win silently).
  std::string twice = paper_json().dump();
  twice.replace(twice.find("\"dx\":"), 5, "\"dx\": 0.004, \"dx\":");
  CHECK(message("twice.json", twice) == "sphfem::scene: /dx must be given once (got a second \"dx\" in the same object)");
  // The same key in two different objects is fine; in an array element it is named by index.
  std::string in_array = paper_json().dump();
  in_array.replace(in_array.find("\"x0\":"), 5, "\"x0\": 0, \"x0\":");
  CHECK(message("in_array.json", in_array).find("sphfem::scene: /water/0/x0 must be given once") == 0);

  // A literal beyond the range of a double.
  std::string huge = paper_json().dump();
  const std::size_t at = huge.find("\"end_time\":");
  huge.replace(at, huge.find_first_of(",}", at) - at, "\"end_time\": 1e400");
  const std::string overflow = message("huge.json", huge);
  CHECK(overflow.find("sphfem::scene: /numerics/end_time must be a number in the range of a double") == 0);
  fs::remove_all(d);
}
TEST_CASE("a scene built in C++ round-trips, including the variants the paper files do not use") {
  sc::Scene s;
  s.name = "variants";
  s.tank = {.width = 2.0,
            .height = 1.0,
            .walls = {.bottom = true, .right = true, .top = true, .left = true},
            .structure_walls = true,
            .motion_amplitude = {0.01, 0.002},
            .motion_omega = 4.0,
            .motion_phase = 0.5};
  s.water = {{.x0 = 0.0, .y0 = 0.0, .width = 0.5, .height = 0.5}, {.x0 = 1.5, .y0 = 0.0, .width = 0.5, .height = 0.2}};
  sc::Plate a;
  a.shape = {.x0 = 1.0, .y0 = 0.0, .width = 0.02, .height = 0.3};
  a.damping = {.type = sc::DampingType::rayleigh, .alpha0 = 0.5, .alpha1 = 1e-4};
  a.element = sc::ElementType::q4;
  a.plane = sc::PlaneModel::stress;
  sc::Plate b;
  b.name = "lid";
  b.shape = {.x0 = 0.0, .y0 = 0.9, .width = 2.0, .height = 0.01};  // spans the tank, clamped to both side walls
  b.clamped = {.right = true, .left = true};
  b.element = sc::ElementType::q4_eas;  // an element of its own
  b.material = {.E = 2e7, .nu = 0.3, .rho = 1100};  // a material of its own
  b.nx = 30;
  b.ny = 1;
  s.plates = {a, b};
  s.numerics.kernel = sc::KernelType::wendland_c2;
  s.numerics.eos = {.type = sc::EosType::linear, .rho0 = 998.0, .c0 = 30.0};
  s.numerics.fluid_integrator = sc::FluidIntegrator::verlet;
  s.numerics.wall_model = sc::WallModelType::fixed_particles;
  s.numerics.structure = {.type = sc::StructureIntegrator::newmark, .gamma = 0.6, .beta = 0.3025, .substeps = 4};
  s.numerics.dt.reset();
  s.numerics.cfl = 0.2;
  s.probes.water_gauges = {0.25, 1.75};
  s.probes.pressure = {{2.0, 0.1}, {1.2, 1.0}};
  s.probes.sensor = {.diameter = 0.004, .face_points = 3, .min_support = 0.5, .time_average = true,
                     .tension = sc::Tension::clip};
  s.quick.dx = 0.01;
  sc::validate(s);
  const json j = sc::to_json(s);
  CHECK(j["numerics"]["dt"] == "adaptive");
  CHECK(j["numerics"]["eos"].contains("gamma") == false);
  CHECK(sc::parse_scene(j) == s);
}

TEST_CASE("the annotated example in docs/scenes.md is a valid scene equal to the shipped one but for its probes") {
  std::ifstream is(fs::path(SPHFEM_SOURCE_DIR) / "docs" / "scenes.md");
  std::stringstream ss;
  ss << is.rdbuf();
  const std::string md = ss.str();
  const auto begin = md.find("```jsonc\n");
  REQUIRE(begin != std::string::npos);
  const auto end = md.find("```", begin + 9);
  REQUIRE(end != std::string::npos);
  const json j = json::parse(md.substr(begin + 9, end - begin - 9), nullptr, true, /*ignore_comments=*/true);
  sc::Scene doc = sc::parse_scene(j);
  const sc::Scene ref = sc::load_scene(scenes_dir / "plate_10mm_damped.json");
  CHECK(doc.probes.pressure.size() == 4);
  doc.probes = ref.probes;
  doc.description = ref.description;
  CHECK(doc == ref);
}

TEST_CASE("numerics.wall_model reaches the fluid's parameters") {
  namespace sph = sphfem::sph;
  sc::Scene s = sc::parse_scene(json::parse(R"({"tank": {"width": 1.0, "height": 0.5}, "dx": 0.05,
      "water": [{"x0": 0, "y0": 0, "width": 0.3, "height": 0.2}]})"));
  CHECK(sc::fluid_params<sphfem::Space2d>(s).wall_model == sph::WallModel::mirror);
  s.numerics.wall_model = sc::WallModelType::fixed_particles;
  CHECK(sc::fluid_params<sphfem::Space2d>(s).wall_model == sph::WallModel::fixed_particles);
}

TEST_CASE("solids are read as vertex lists or rectangles, round-trip, and reach the fluid with the water around them") {
  namespace sph = sphfem::sph;
  const json j = json::parse(R"({"tank": {"width": 1.0, "height": 0.5}, "dx": 0.05,
      "water": [{"x0": 0, "y0": 0, "width": 0.5, "height": 0.2}],
      "solids": [{"vertices": [[0, 0], [0.2, 0], [0, 0.1]]}, {"x0": 0.3, "y0": 0, "width": 0.1, "height": 0.1}]})");
  const sc::Scene s = sc::parse_scene(j);
  REQUIRE(s.solids.size() == 2);
  CHECK(s.solids[0].vertices.size() == 3);
  CHECK(s.solids[1].vertices == std::vector<sc::Point>{{0.3, 0.0}, {0.4, 0.0}, {0.4, 0.1}, {0.3, 0.1}});
  CHECK_NOTHROW(sc::validate(s));
  CHECK(sc::parse_scene(sc::to_json(s)) == s);
  const auto params = sc::fluid_params<sphfem::Space2d>(s);
  REQUIRE(params.solids.size() == 2);
  CHECK(params.solids[1].vertices[2] == sphfem::Space2d::Vector(0.4, 0.1));
  // 10 x 4 sites; the rectangle holds 2 x 2, the triangle the 4 below its
  // hypotenuse y = 0.1 - x/2: x = 0.025, 0.075, 0.125 at y = 0.025 and x = 0.025 at 0.075.
  const sph::Tait eos{.rho0 = 1000, .c0 = 20};
  CHECK(sc::water<sphfem::Space2d>(s, eos).size() == 40 - 4 - 4);
  CHECK(error_of(with(j, "/solids/0", json::object({{"vertices", 3}}))) ==
        "sphfem::scene: /solids/0/vertices must be a list of points [[x, y], ...], m (got 3)");
  CHECK(error_of(with(j, "/solids/1/depth", 1)).find("/solids/1/depth must be a known key") != std::string::npos);
  // A motion: a gate lifted 0.1 m in 0.1 s, and an oscillation; read, round-tripped, built.
  json moving = with(j, "/solids/0/motion", json::parse(R"({"times": [0, 0.1], "offsets": [[0, 0], [0, 0.1]]})"));
  moving = with(moving, "/solids/1/motion", json::parse(R"({"amplitude": [0.01, 0], "omega": 3.0})"));
  const sc::Scene m = sc::parse_scene(moving);
  CHECK(m.solids[0].moves());
  CHECK(m.solids[1].omega == 3.0);
  CHECK(sc::parse_scene(sc::to_json(m)) == m);
  const auto motions = sc::motions<sphfem::Space2d>(m);
  REQUIRE(motions.size() == 2);
  CHECK(motions[0].offset(0.05).y() == doctest::Approx(0.05));
  CHECK(motions[1].velocity(0.0).x() == doctest::Approx(0.03));
  CHECK(error_of(with(j, "/solids/1/motion", json::parse(R"({"speed": 1})"))).find("/solids/1/motion/speed must be a known key") !=
        std::string::npos);
}

TEST_CASE("wall conditions, a periodic x and the laminar viscosity are read, round-trip and reach the fluid") {
  namespace sph = sphfem::sph;
  using V = sphfem::Space2d::Vector;
  const json j = json::parse(R"({"tank": {"width": 0.4, "height": 0.1, "walls": ["bottom", "top"], "no_slip": ["bottom", "top"],
      "wall_speed": {"top": 0.05}, "periodic_x": true}, "dx": 0.01, "gravity": [0, 0],
      "water": [{"x0": 0, "y0": 0, "width": 0.4, "height": 0.1}],
      "solids": [{"x0": 0.1, "y0": 0.04, "width": 0.02, "height": 0.02, "no_slip": true}],
      "numerics": {"eos": {"c0": 1.0}, "viscosity": {"model": "laminar", "nu": 1e-3}}})");
  const sc::Scene s = sc::parse_scene(j);
  CHECK_NOTHROW(sc::validate(s));
  CHECK(s.tank.no_slip == sc::Edges{.bottom = true, .top = true});
  CHECK(s.tank.wall_speed == std::array<double, 4>{0.0, 0.0, 0.05, 0.0});
  CHECK(s.numerics.viscosity == sc::ViscosityModel::laminar);
  CHECK(s.numerics.nu == 1e-3);
  CHECK(s.solids[0].no_slip);
  CHECK(sc::parse_scene(sc::to_json(s)) == s);
  const auto params = sc::fluid_params<sphfem::Space2d>(s);
  CHECK(params.tank.periodic == std::array<bool, 2>{true, false});
  CHECK(params.tank.no_slip == std::array<bool, 4>{false, false, true, true});
  CHECK(params.tank.wall_velocity[3] == V(0.05, 0));
  CHECK(params.tank.wall_velocity[2] == V(0, 0));
  CHECK(params.solid_no_slip == std::vector<bool>{true});
  CHECK_NOTHROW(params.tank.validate());
  // The keys of one viscosity model are refused with the other.
  CHECK(error_of(with(j, "/numerics/viscosity/alpha", 1.0))
            .find("/numerics/viscosity/alpha must not be given for viscosity model \"laminar\"") != std::string::npos);
  CHECK(error_of(with(j, "/numerics/viscosity/model", "monaghan")).find("/numerics/viscosity/nu must not be given") !=
        std::string::npos);
  CHECK(error_of(with(j, "/tank/wall_speed/middle", 1.0)).find("/tank/wall_speed/middle must be a known key") !=
        std::string::npos);
}

TEST_CASE("3-D scenes: boxes in 3-D coordinates read into section and depth, build, round-trip and refuse 2-D keys") {
  std::ifstream is(scenes_dir / "plate_3d.json");
  const json j = json::parse(is);
  const sc::Scene s = sc::parse_scene(j);
  CHECK(s.dimension == 3);
  CHECK(s.tank.depth == 0.2);
  CHECK(s.tank.walls == sc::Edges{.bottom = true, .right = true, .left = true, .front = true, .back = true});
  // The file's (x, y, z) with z up: the section holds (x, z), the depth holds y.
  const sc::Plate& p = s.plates.front();
  CHECK(p.shape == sc::Rect{.x0 = 0.395, .y0 = 0.0, .width = 0.01, .height = 0.1, .depth0 = 0.05, .depth = 0.1});
  CHECK(p.nx == 2);
  CHECK(p.nd == 4);
  CHECK(p.ny == 15);
  CHECK(p.element == sc::ElementType::q4_eas);
  CHECK(s.gravity == sc::Point{0.0, -9.81});
  CHECK(s.gravity_depth == 0.0);
  CHECK(s.probes.pressure.front() == sc::Point{0.8, 0.02});
  CHECK(s.probes.pressure_depth.front() == 0.1);
  CHECK(sc::to_json(s)["plates"][0]["divisions"] == json::array({2, 4, 15}));
  CHECK(sc::to_json(s)["plates"][0]["element"] == "hex8_eas");
  REQUIRE(s.quick.dt.has_value());
  CHECK(sc::quick_version(s).numerics.dt == 5e-5);

  // Built in the library's 3-D space: the water box on its lattice, the plate's hexahedra.
  using S3 = sphfem::Space3d;
  const sphfem::sph::Tait eos{.rho0 = 1000, .c0 = 28, .gamma = 7};
  const auto water = sc::water<S3>(s, eos);
  CHECK(water.size() == 40 * 40 * 80);
  CHECK(water.x().row(1).maxCoeff() == doctest::Approx(0.2 - 0.0025));
  CHECK(water.x().row(2).maxCoeff() == doctest::Approx(0.4 - 0.0025));
  const auto pm = sc::plate_mesh<S3>(s);
  CHECK(pm.mesh.num_nodes() == 3 * 5 * 16);
  CHECK(pm.mesh.num_elements() == 2 * 4 * 15);
  const auto tip = sc::tip_nodes(p, pm.plates.front());
  REQUIRE(tip.size() == 1);
  const auto x_tip = pm.mesh.node(tip.front());
  CHECK(x_tip[0] == doctest::Approx(0.4));
  CHECK(x_tip[1] == doctest::Approx(0.1));
  CHECK(x_tip[2] == doctest::Approx(0.1));
  const sphfem::sph::Tank<S3> tank = sc::tank<S3>(s);
  CHECK(tank.box.hi == S3::Vector(0.8, 0.2, 0.6));
  CHECK(tank.walls == std::array<bool, 6>{true, true, true, true, true, false});

  // The tank's faces may hold the plate's nodes (fem::Structure::set_walls) in 3-D too.
  const sc::Scene held = sc::parse_scene(with(j, "/tank/structure_walls", true));
  CHECK(held.tank.structure_walls);
  const sphfem::fem::RigidWalls<S3> rigid = sc::structure_walls<S3>(held);
  CHECK(rigid.box.hi == S3::Vector(0.8, 0.2, 0.6));
  CHECK(rigid.walls == tank.walls);
  CHECK(sc::to_json(held)["tank"]["structure_walls"] == true);

  // Where the depth ranges are apart, a water block beside the plate does not overlap it.
  json beside = j;
  beside["water"].push_back({{"x0", 0.39}, {"y0", 0.0}, {"z0", 0.0}, {"width", 0.02}, {"depth", 0.05}, {"height", 0.1}});
  CHECK(error_of(beside) == "no error");
  beside["water"][1]["depth"] = 0.06;
  CHECK(error_of(beside) ==
        "sphfem::scene: /water/1 must not overlap the plate /plates/0 (x [0.395, 0.405], y [0.05, 0.15], z [0, 0.1]) "
        "(got x [0.39, 0.41], y [0, 0.06], z [0, 0.1])");

  // The 2-D keys and forms a 3-D scene refuses, and the 3-D ones a 2-D scene refuses.
  CHECK(error_of(with(j, "/dimension", 4)) == "sphfem::scene: /dimension must be 2 or 3 (got 4)");
  CHECK(error_of(with(j, "/tank/periodic_x", true)).starts_with(
      "sphfem::scene: /tank/periodic_x must not be given in a 3-D scene"));
  CHECK(error_of(with(j, "/plates/0/plane", "strain")).starts_with(
      "sphfem::scene: /plates/0/plane must not be given in a 3-D scene"));
  CHECK(error_of(with(j, "/plates/0/divisions", json::array({2, 15})))
            == "sphfem::scene: /plates/0/divisions must be [nx, ny, nz]: three integers >= 1 (got [2,15])");
  CHECK(error_of(with(j, "/plates/0/element", "q4_eas")) ==
        "sphfem::scene: /plates/0/element must be one of \"hex8\", \"hex8_eas\", \"hex8_eas_neo_hookean\" (got \"q4_eas\")");
  CHECK(error_of(with(j, "/plates/0/divisions/1", 0)) == "sphfem::scene: /plates/0/divisions/1 must be in [1, 100000] (got 0)");
  CHECK(error_of(with(j, "/water/0/depth", 0.0)) == "sphfem::scene: /water/0/depth must be finite and > 0 (got 0)");
  CHECK(error_of(with(j, "/probes/water_gauges", json::array({0.3}))).starts_with(
      "sphfem::scene: /probes/water_gauges must be empty in a 3-D scene"));
  CHECK(error_of(with(j, "/plates/0/clamped", json::array({"front"}))) ==
        "sphfem::scene: /plates/0/clamped must name faces that lie on a solid wall of the tank (a clamp needs something "
        "to hold it) (got \"front\" at y = 0.05)");
  CHECK(error_of(with(paper_json(), "/plates/0/clamped", json::array({"bottom", "back"}))) ==
        "sphfem::scene: /plates/0/clamped/1 must be one of \"bottom\", \"right\", \"top\", \"left\" (got \"back\")");
  CHECK(error_of(with(j, "/plates/0/clamped", json::array({"middle"}))) ==
        "sphfem::scene: /plates/0/clamped/0 must be one of \"bottom\", \"right\", \"top\", \"left\", \"front\", \"back\" "
        "(got \"middle\")");
  {
    // Built in C++ the 2-D scene may still name a face: validate refuses it.
    sc::Scene two = sc::parse_scene(paper_json());
    two.plates[0].clamped.back = true;
    CHECK_THROWS_WITH_AS(sc::validate(two),
                         "sphfem::scene: /plates/0/clamped must list no \"front\" or \"back\" in a 2-D scene (faces of a 3-D "
                         "box) (got \"front\" or \"back\")",
                         std::invalid_argument);
  }
  CHECK(error_of(with(with(j, "/numerics/dt", "adaptive"), "/quick/dt", 5e-5)) ==
        "sphfem::scene: /quick/dt must not be given when /numerics/dt is \"adaptive\" (got 5e-05)");

  // The extruded scene: every node not clamped held in depth.
  const sc::Scene e = sc::load_scene(scenes_dir / "plate_10mm_extruded_3d.json");
  const auto em = sc::plate_mesh<S3>(e);
  CHECK(em.constraints.dofs().size() == static_cast<std::size_t>(3 * 10 + (em.mesh.num_nodes() - 10)));
}
