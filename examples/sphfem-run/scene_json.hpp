#pragma once
/// \file
/// The JSON scene format of `sphfem-run` (docs/scenes.md): a strict reader into
/// `sphfem::scenes::Scene` and the writer used to echo a scene into summary.json.
/// Kept out of include/ because the library itself depends on C++20 + Eigen only.
///
/// Strict means: unknown keys, wrong types, missing required keys and keys that do
/// not belong to the chosen variant (e.g. `theta` for a Newmark integrator) are
/// rejected with `std::invalid_argument("sphfem::scene: <JSON pointer> must <rule>
/// (got <value>)")`; after the types, `sphfem::scenes::validate` checks the ranges
/// and the geometry with the same pointers.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include <sphfem/core/error.hpp>
#include <sphfem/scenes/scene.hpp>

namespace sphfem::scenes {

namespace json_detail {

using nlohmann::json;

/// The JSON text of a value, shortened for messages.
[[nodiscard]] inline std::string show(const json& v) {
  std::string d = v.dump();
  if (d.size() > 80) d = d.substr(0, 77) + "...";
  return d;
}

[[noreturn]] inline void bad(const std::string& path, const std::string& rule, const std::string& got) {
  invalid("scene", path, rule, got);
}

/// A key as a JSON-pointer token (RFC 6901: `~` -> `~0`, `/` -> `~1`).
[[nodiscard]] inline std::string token(const std::string& key) {
  std::string r;
  for (char c : key) {
    if (c == '~')
      r += "~0";
    else if (c == '/')
      r += "~1";
    else
      r += c;
  }
  return r;
}

[[nodiscard]] inline std::string join(const std::vector<std::string>& v) {
  std::string r;
  for (std::size_t k = 0; k < v.size(); ++k) r += (k ? ", " : "") + v[k];
  return r;
}

inline double number(const json& v, const std::string& path, const std::string& what) {
  if (!v.is_number()) bad(path, "be " + what, show(v));
  return v.get<double>();
}

inline long long integer(const json& v, const std::string& path, const std::string& what) {
  if (!v.is_number_integer()) bad(path, "be " + what, show(v));
  return v.get<long long>();
}

inline bool boolean(const json& v, const std::string& path) {
  if (!v.is_boolean()) bad(path, "be true or false", show(v));
  return v.get<bool>();
}

inline std::string string(const json& v, const std::string& path) {
  if (!v.is_string()) bad(path, "be a string", show(v));
  return v.get<std::string>();
}

inline const json& array(const json& v, const std::string& path, const std::string& what) {
  if (!v.is_array()) bad(path, "be " + what, show(v));
  return v;
}

/// Reads a string that must name one of the enumerators of `E`.
template <class E>
E enumerator(const json& v, const std::string& path) {
  constexpr int count = sphfem::scenes::enumerator_count<E>();
  std::vector<std::string> names;
  for (int k = 0; k < count; ++k) names.push_back(std::string("\"") + to_string(static_cast<E>(k)) + "\"");
  const std::string rule = "be one of " + join(names);
  if (!v.is_string()) bad(path, rule, show(v));
  const std::string s = v.get<std::string>();
  for (int k = 0; k < count; ++k)
    if (s == to_string(static_cast<E>(k))) return static_cast<E>(k);
  bad(path, rule, show(v));
}

/// An object whose keys must come from `allowed`; accessors name the JSON path.
class ObjectReader {
 public:
  ObjectReader(const json& j, std::string path, std::initializer_list<const char*> allowed)
      : j_(j), path_(std::move(path)), allowed_(allowed.begin(), allowed.end()) {
    if (!j_.is_object()) bad(path_.empty() ? "/" : path_, "be an object {...}", show(j_));
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      bool known = false;
      for (const std::string& a : allowed_) known = known || a == it.key();
      if (!known) bad(at(it.key()), "be a known key (one of: " + join(allowed_) + ")", "an unknown key");
    }
  }
  /// JSON pointer of `key`.
  [[nodiscard]] std::string at(const std::string& key) const { return path_ + "/" + token(key); }
  /// The value of `key`, or nullptr.
  [[nodiscard]] const json* find(const std::string& key) const {
    const auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }
  [[nodiscard]] bool has(const std::string& key) const { return find(key) != nullptr; }
  /// The value of a required key; `what` describes the expected value.
  [[nodiscard]] const json& need(const std::string& key, const std::string& what) const {
    const json* v = find(key);
    if (!v) bad(at(key), "be given (" + what + ")", "nothing");
    return *v;
  }
  /// Rejects `key` when present (it does not belong to the chosen variant).
  void forbid(const std::string& key, const std::string& why) const {
    if (const json* v = find(key)) bad(at(key), "not be given " + why, show(*v));
  }
  [[nodiscard]] double num(const std::string& key, const std::string& what) const {
    return number(need(key, "a number " + what), at(key), "a number " + what);
  }
  [[nodiscard]] double num(const std::string& key, const std::string& what, double def) const {
    const json* v = find(key);
    return v ? number(*v, at(key), "a number " + what) : def;
  }
  [[nodiscard]] long long integer_or(const std::string& key, const std::string& what, long long def) const {
    const json* v = find(key);
    return v ? integer(*v, at(key), "an integer " + what) : def;
  }
  [[nodiscard]] bool boolean_or(const std::string& key, bool def) const {
    const json* v = find(key);
    return v ? boolean(*v, at(key)) : def;
  }
  [[nodiscard]] std::string string_or(const std::string& key, std::string def) const {
    const json* v = find(key);
    return v ? string(*v, at(key)) : def;
  }
  template <class E>
  [[nodiscard]] E enum_or(const std::string& key, E def) const {
    const json* v = find(key);
    return v ? enumerator<E>(*v, at(key)) : def;
  }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  const json& j_;
  std::string path_;
  std::vector<std::string> allowed_;
};

/// A list of sides: those of a rectangle, and in 3-D (`dim` 3) also "front", "back".
inline Edges edges(const json& v, const std::string& path, int dim = 2) {
  array(v, path,
        dim == 3 ? R"(a list of faces, e.g. ["bottom"] (faces: "bottom", "right", "top", "left", "front", "back"))"
                 : R"(a list of sides, e.g. ["bottom"] (sides: "bottom", "right", "top", "left"))");
  const int count = dim == 3 ? 6 : 4;
  std::vector<std::string> names;
  for (int k = 0; k < count; ++k) names.push_back(std::string("\"") + to_string(static_cast<Edge>(k)) + "\"");
  Edges e;
  for (std::size_t k = 0; k < v.size(); ++k) {
    const std::string p = path + "/" + std::to_string(k);
    const std::string rule = "be one of " + join(names);
    if (!v[k].is_string()) bad(p, rule, show(v[k]));
    int found = -1;
    for (int i = 0; i < count; ++i)
      if (v[k].get<std::string>() == to_string(static_cast<Edge>(i))) found = i;
    if (found < 0) bad(p, rule, show(v[k]));
    const Edge side = static_cast<Edge>(found);
    if (e.has(side)) bad(p, "not repeat a side", show(v[k]));
    switch (side) {
      case Edge::bottom: e.bottom = true; break;
      case Edge::right: e.right = true; break;
      case Edge::top: e.top = true; break;
      case Edge::left: e.left = true; break;
      case Edge::front: e.front = true; break;
      case Edge::back: e.back = true; break;
    }
  }
  return e;
}

inline json edges_json(const Edges& e) {
  json a = json::array();
  for (Edge s : {Edge::bottom, Edge::right, Edge::top, Edge::left, Edge::front, Edge::back})
    if (e.has(s)) a.push_back(to_string(s));
  return a;
}

/// The numbers of a point of `n` coordinates, m.
inline std::vector<double> coordinates(const json& v, const std::string& path, std::size_t n) {
  const std::string what = n == 3 ? "a point [x, y, z] of three numbers, m" : "a point [x, y] of two numbers, m";
  if (!v.is_array() || v.size() != n) bad(path, "be " + what, show(v));
  std::vector<double> c;
  for (std::size_t k = 0; k < n; ++k) c.push_back(number(v[k], path + "/" + std::to_string(k), "a number in m"));
  return c;
}

inline Point point(const json& v, const std::string& path) {
  const std::string what = "a point [x, y] of two numbers, m";
  if (!v.is_array() || v.size() != 2) bad(path, "be " + what, show(v));
  return {number(v[0], path + "/0", "a number in m"), number(v[1], path + "/1", "a number in m")};
}

inline Rect rect(const json& v, const std::string& path) {
  const ObjectReader o(v, path, {"x0", "y0", "width", "height"});
  return {.x0 = o.num("x0", "in m"), .y0 = o.num("y0", "in m"), .width = o.num("width", "> 0 in m"),
          .height = o.num("height", "> 0 in m")};
}

inline void motion(const json& v, const std::string& path, Solid& s) {
  const ObjectReader o(v, path, {"times", "offsets", "amplitude", "omega", "phase"});
  if (const json* t = o.find("times")) {
    array(*t, o.at("times"), "a list of times, s");
    for (std::size_t k = 0; k < t->size(); ++k) s.times.push_back(number((*t)[k], o.at("times") + "/" + std::to_string(k), "a time in s"));
  }
  if (const json* d = o.find("offsets")) {
    array(*d, o.at("offsets"), "a list of offsets [[dx, dy], ...], m");
    for (std::size_t k = 0; k < d->size(); ++k) s.offsets.push_back(point((*d)[k], o.at("offsets") + "/" + std::to_string(k)));
  }
  if (const json* a = o.find("amplitude")) s.amplitude = point(*a, o.at("amplitude"));
  s.omega = o.num("omega", ">= 0 in rad/s", s.omega);
  s.phase = o.num("phase", "in rad", s.phase);
}

inline Solid solid(const json& v, const std::string& path) {
  Solid s;
  if (v.is_object() && v.contains("vertices")) {
    const ObjectReader o(v, path, {"vertices", "motion", "no_slip"});
    const json& list = *o.find("vertices");
    const std::string lp = o.at("vertices");
    array(list, lp, "a list of points [[x, y], ...], m");
    for (std::size_t k = 0; k < list.size(); ++k) s.vertices.push_back(point(list[k], lp + "/" + std::to_string(k)));
    if (const json* m = o.find("motion")) motion(*m, o.at("motion"), s);
    s.no_slip = o.boolean_or("no_slip", s.no_slip);
    return s;
  }
  const ObjectReader o(v, path, {"x0", "y0", "width", "height", "motion", "no_slip"});
  const Rect r{.x0 = o.num("x0", "in m"), .y0 = o.num("y0", "in m"), .width = o.num("width", "> 0 in m"),
               .height = o.num("height", "> 0 in m")};
  s.vertices = {{r.x0, r.y0}, {r.x1(), r.y0}, {r.x1(), r.y1()}, {r.x0, r.y1()}};
  if (const json* m = o.find("motion")) motion(*m, o.at("motion"), s);
  s.no_slip = o.boolean_or("no_slip", s.no_slip);
  return s;
}

inline Tank tank(const json& v, const std::string& path) {
  const ObjectReader o(v, path,
                       {"width", "height", "walls", "no_slip", "wall_speed", "periodic_x", "structure_walls", "motion"});
  Tank t;
  t.width = o.num("width", "> 0 in m");
  t.height = o.num("height", "> 0 in m");
  if (const json* w = o.find("walls")) t.walls = edges(*w, o.at("walls"));
  if (const json* w = o.find("no_slip")) t.no_slip = edges(*w, o.at("no_slip"));
  if (const json* w = o.find("wall_speed")) {
    const ObjectReader so(*w, o.at("wall_speed"), {"bottom", "right", "top", "left"});
    for (const Edge e : {Edge::bottom, Edge::right, Edge::top, Edge::left})
      t.wall_speed[static_cast<std::size_t>(e)] = so.num(to_string(e), "in m/s along the wall (+x, or +y for a side)", 0.0);
  }
  t.periodic_x = o.boolean_or("periodic_x", t.periodic_x);
  t.structure_walls = o.boolean_or("structure_walls", t.structure_walls);
  if (const json* m = o.find("motion")) {
    const ObjectReader mo(*m, o.at("motion"), {"amplitude", "omega", "phase"});
    t.motion_amplitude = point(mo.need("amplitude", "[ax, ay], m"), mo.at("amplitude"));
    t.motion_omega = mo.num("omega", ">= 0 in rad/s");
    t.motion_phase = mo.num("phase", "in rad", t.motion_phase);
  }
  return t;
}

inline Damping damping(const json& v, const std::string& path) {
  const ObjectReader o(v, path, {"type", "zeta", "modes", "alpha0", "alpha1"});
  Damping d;
  d.type = enumerator<DampingType>(o.need("type", R"("none", "zeta" or "rayleigh")"), o.at("type"));
  const std::string why = std::string("for damping type \"") + to_string(d.type) + "\"";
  if (d.type == DampingType::zeta) {
    d.zeta = o.num("zeta", "in [0, 1] (the damping ratio)");
    if (const json* m = o.find("modes")) {
      const std::string p = o.at("modes");
      if (!m->is_array() || m->size() != 2) bad(p, "be two mode numbers [i, j], e.g. [1, 2]", show(*m));
      d.mode_i = static_cast<int>(integer((*m)[0], p + "/0", "an integer mode number >= 1"));
      d.mode_j = static_cast<int>(integer((*m)[1], p + "/1", "an integer mode number >= 1"));
    }
    o.forbid("alpha0", why);
    o.forbid("alpha1", why);
  } else if (d.type == DampingType::rayleigh) {
    d.alpha0 = o.num("alpha0", ">= 0 in 1/s");
    d.alpha1 = o.num("alpha1", ">= 0 in s");
    o.forbid("zeta", why);
    o.forbid("modes", why);
  } else {
    for (const char* k : {"zeta", "modes", "alpha0", "alpha1"}) o.forbid(k, why);
  }
  return d;
}

inline json damping_json(const Damping& d) {
  json j{{"type", to_string(d.type)}};
  if (d.type == DampingType::zeta) {
    j["zeta"] = d.zeta;
    j["modes"] = {d.mode_i, d.mode_j};
  } else if (d.type == DampingType::rayleigh) {
    j["alpha0"] = d.alpha0;
    j["alpha1"] = d.alpha1;
  }
  return j;
}

inline Plate plate(const json& v, const std::string& path) {
  const ObjectReader o(v, path,
                       {"name", "x0", "y0", "width", "height", "base", "thickness", "clamped", "material", "damping",
                        "element", "divisions", "plane"});
  Plate p;
  p.name = o.string_or("name", "plate");
  if (o.has("base")) {
    // Base-point form: the plate stands on `base` (mid-point of its bottom side).
    const std::string why = "together with \"base\" (give either base + thickness + height or x0, y0, width, height)";
    for (const char* k : {"x0", "y0", "width"}) o.forbid(k, why);
    const Point b = point(*o.find("base"), o.at("base"));
    const double t = o.num("thickness", "> 0 in m");
    p.shape = {.x0 = b[0] - 0.5 * t, .y0 = b[1], .width = t, .height = o.num("height", "> 0 in m")};
  } else {
    o.forbid("thickness", "without \"base\" (use width for the rectangle form)");
    p.shape = {.x0 = o.num("x0", "in m"), .y0 = o.num("y0", "in m"), .width = o.num("width", "> 0 in m"),
               .height = o.num("height", "> 0 in m")};
  }
  p.clamped = o.has("clamped") ? edges(*o.find("clamped"), o.at("clamped")) : Edges{.bottom = true};
  {
    const std::string mp = o.at("material");
    const ObjectReader m(o.need("material", R"(an object {"E", "nu", "rho"})"), mp, {"E", "nu", "rho"});
    p.material = {.E = m.num("E", "> 0 in Pa"), .nu = m.num("nu", "in (-1, 0.5)"), .rho = m.num("rho", "> 0 in kg/m^3")};
  }
  if (const json* d = o.find("damping")) p.damping = damping(*d, o.at("damping"));
  p.element = o.enum_or<ElementType>("element", ElementType::q4_eas);
  {
    const std::string dp = o.at("divisions");
    const json& d = o.need("divisions", "[nx, ny]: elements along x and y");
    if (!d.is_array() || d.size() != 2) bad(dp, "be [nx, ny]: two integers >= 1", show(d));
    p.nx = static_cast<Index>(integer(d[0], dp + "/0", "an integer >= 1"));
    p.ny = static_cast<Index>(integer(d[1], dp + "/1", "an integer >= 1"));
  }
  p.plane = o.enum_or<PlaneModel>("plane", PlaneModel::strain);
  return p;
}

// 3-D scenes: the file is in the library's 3-D coordinates (z up, y the depth);
// the scene holds the vertical section (x, z as its x, y) and the depths.

/// A box {x0, y0, z0, width, depth, height} as the section's rectangle and its depth.
inline Rect box(const ObjectReader& o) {
  return {.x0 = o.num("x0", "in m"), .y0 = o.num("z0", "in m (the bottom)"), .width = o.num("width", "> 0 in m (along x)"),
          .height = o.num("height", "> 0 in m (along z)"), .depth0 = o.num("y0", "in m (the front)"),
          .depth = o.num("depth", "> 0 in m (along y)")};
}

inline const char* only_2d = "in a 3-D scene (2-D only; docs/scenes.md, \"3-D scenes\")";

inline Tank tank_3d(const json& v, const std::string& path) {
  const ObjectReader o(v, path, {"width", "depth", "height", "walls", "no_slip", "wall_speed", "periodic_x",
                                 "structure_walls", "motion"});
  for (const char* k : {"no_slip", "wall_speed", "periodic_x", "motion"}) o.forbid(k, only_2d);
  Tank t;
  t.width = o.num("width", "> 0 in m (along x)");
  t.depth = o.num("depth", "> 0 in m (along y)");
  t.height = o.num("height", "> 0 in m (along z)");
  t.walls = {.bottom = true, .right = true, .top = false, .left = true, .front = true, .back = true};
  if (const json* w = o.find("walls")) t.walls = edges(*w, o.at("walls"), 3);
  t.structure_walls = o.boolean_or("structure_walls", t.structure_walls);
  return t;
}

inline Plate plate_3d(const json& v, const std::string& path) {
  const ObjectReader o(v, path,
                       {"name", "x0", "y0", "z0", "width", "depth", "height", "clamped", "material", "damping",
                        "element", "divisions", "hold_depth", "base", "thickness", "plane"});
  for (const char* k : {"base", "thickness", "plane"}) o.forbid(k, only_2d);
  Plate p;
  p.name = o.string_or("name", "plate");
  p.shape = box(o);
  p.clamped = o.has("clamped") ? edges(*o.find("clamped"), o.at("clamped"), 3) : Edges{.bottom = true};
  {
    const std::string mp = o.at("material");
    const ObjectReader m(o.need("material", R"(an object {"E", "nu", "rho"})"), mp, {"E", "nu", "rho"});
    p.material = {.E = m.num("E", "> 0 in Pa"), .nu = m.num("nu", "in (-1, 0.5)"), .rho = m.num("rho", "> 0 in kg/m^3")};
  }
  if (const json* d = o.find("damping")) p.damping = damping(*d, o.at("damping"));
  if (const json* e = o.find("element")) {
    std::vector<std::string> names;
    for (int k = 0; k < enumerator_count<ElementType>(); ++k)
      names.push_back(std::string("\"") + to_string_3d(static_cast<ElementType>(k)) + "\"");
    bool known = false;
    for (int k = 0; k < enumerator_count<ElementType>() && !known; ++k)
      if (e->is_string() && e->get<std::string>() == to_string_3d(static_cast<ElementType>(k))) {
        p.element = static_cast<ElementType>(k);
        known = true;
      }
    if (!known) bad(o.at("element"), "be one of " + join(names), show(*e));
  }
  {
    const std::string dp = o.at("divisions");
    const json& d = o.need("divisions", "[nx, ny, nz]: elements along x, y and z");
    if (!d.is_array() || d.size() != 3) bad(dp, "be [nx, ny, nz]: three integers >= 1", show(d));
    p.nx = static_cast<Index>(integer(d[0], dp + "/0", "an integer >= 1"));
    p.nd = static_cast<Index>(integer(d[1], dp + "/1", "an integer >= 1"));
    p.ny = static_cast<Index>(integer(d[2], dp + "/2", "an integer >= 1"));
  }
  p.hold_depth = o.boolean_or("hold_depth", p.hold_depth);
  return p;
}

inline Numerics numerics(const json& v, const std::string& path) {
  const ObjectReader o(v, path,
                       {"kernel", "h_over_dx", "eos", "viscosity", "xsph_eps", "delta", "fluid_integrator",
                        "wall_model", "structure", "dt", "cfl", "end_time"});
  Numerics n;
  n.kernel = o.enum_or<KernelType>("kernel", n.kernel);
  n.h_over_dx = o.num("h_over_dx", "in [1, 3]", n.h_over_dx);
  if (const json* e = o.find("eos")) {
    const ObjectReader eo(*e, o.at("eos"), {"type", "rho0", "gamma", "c0"});
    n.eos.type = eo.enum_or<EosType>("type", n.eos.type);
    n.eos.rho0 = eo.num("rho0", "> 0 in kg/m^3", n.eos.rho0);
    if (n.eos.type == EosType::tait)
      n.eos.gamma = eo.num("gamma", "in [1, 10]", n.eos.gamma);
    else
      eo.forbid("gamma", "for eos type \"linear\"");
    if (const json* c = eo.find("c0")) {
      if (c->is_string() && c->get<std::string>() == "auto")
        n.eos.c0.reset();
      else
        n.eos.c0 = number(*c, eo.at("c0"), R"(a number > 0 (m/s) or "auto")");
    }
  }
  if (const json* vi = o.find("viscosity")) {
    const ObjectReader vo(*vi, o.at("viscosity"), {"model", "alpha", "beta", "nu"});
    n.viscosity = vo.enum_or<ViscosityModel>("model", n.viscosity);
    const std::string why = std::string("for viscosity model \"") + to_string(n.viscosity) + "\"";
    if (n.viscosity == ViscosityModel::monaghan) {
      n.alpha = vo.num("alpha", ">= 0", n.alpha);
      n.beta = vo.num("beta", ">= 0", n.beta);
      vo.forbid("nu", why);
    } else {
      n.nu = vo.num("nu", "> 0 in m^2/s", n.nu);
      vo.forbid("alpha", why);
      vo.forbid("beta", why);
    }
  }
  n.xsph_eps = o.num("xsph_eps", "in [0, 1]", n.xsph_eps);
  n.delta = o.num("delta", "in [0, 1]", n.delta);
  n.fluid_integrator = o.enum_or<FluidIntegrator>("fluid_integrator", n.fluid_integrator);
  n.wall_model = o.enum_or<WallModelType>("wall_model", n.wall_model);
  if (const json* st = o.find("structure")) {
    const ObjectReader so(*st, o.at("structure"), {"type", "theta", "gamma", "beta", "substeps"});
    StructureScheme& s = n.structure;
    s.type = so.enum_or<StructureIntegrator>("type", s.type);
    const std::string why = std::string("for structure type \"") + to_string(s.type) + "\"";
    if (s.type == StructureIntegrator::wilson)
      s.theta = so.num("theta", "in [1, 2]", s.theta);
    else
      so.forbid("theta", why);
    if (s.type == StructureIntegrator::newmark) {
      s.gamma = so.num("gamma", "in [0.5, 1]", s.gamma);
      s.beta = so.num("beta", "in (0, 0.5]", s.beta);
    } else {
      so.forbid("gamma", why);
      so.forbid("beta", why);
    }
    s.substeps = static_cast<int>(so.integer_or("substeps", "in [1, 1000]", s.substeps));
  }
  if (const json* dt = o.find("dt")) {
    if (dt->is_string() && dt->get<std::string>() == "adaptive")
      n.dt.reset();
    else
      n.dt = number(*dt, o.at("dt"), R"(a number > 0 (s) or "adaptive")");
  }
  n.cfl = o.num("cfl", "in (0, 1]", n.cfl);
  n.end_time = o.num("end_time", "> 0 in s", n.end_time);
  return n;
}

inline Probes probes(const json& v, const std::string& path, int dim) {
  const ObjectReader o(v, path, {"pressure", "sensor", "plate_tip", "surge_front", "water_gauges", "rate_hz"});
  Probes p;
  if (const json* se = o.find("sensor")) {
    const ObjectReader so(*se, o.at("sensor"), {"diameter", "face_points", "min_support", "time_average", "tension"});
    PressureSensor& ps = p.sensor;
    ps.diameter = so.num("diameter", ">= 0 in m", ps.diameter);
    ps.face_points = static_cast<int>(so.integer_or("face_points", "in [1, 64]", ps.face_points));
    ps.min_support = so.num("min_support", "in [0, 1)", ps.min_support);
    ps.time_average = so.boolean_or("time_average", ps.time_average);
    ps.tension = so.enum_or<Tension>("tension", ps.tension);
  }
  if (const json* pr = o.find("pressure")) {
    const std::string pp = o.at("pressure");
    array(*pr, pp, dim == 3 ? "a list of points [[x, y, z], ...], m" : "a list of points [[x, y], ...], m");
    for (std::size_t k = 0; k < pr->size(); ++k) {
      const std::vector<double> c = coordinates((*pr)[k], pp + "/" + std::to_string(k), static_cast<std::size_t>(dim));
      p.pressure.push_back(dim == 3 ? Point{c[0], c[2]} : Point{c[0], c[1]});
      if (dim == 3) p.pressure_depth.push_back(c[1]);
    }
  }
  p.plate_tip = o.boolean_or("plate_tip", p.plate_tip);
  p.surge_front = o.boolean_or("surge_front", p.surge_front);
  if (const json* g = o.find("water_gauges")) {
    const std::string gp = o.at("water_gauges");
    array(*g, gp, "a list of x positions, m");
    for (std::size_t k = 0; k < g->size(); ++k)
      p.water_gauges.push_back(number((*g)[k], gp + "/" + std::to_string(k), "a number in m"));
  }
  p.rate_hz = o.num("rate_hz", "> 0 in Hz", p.rate_hz);
  return p;
}

}  // namespace json_detail

/// Reads a scene from parsed JSON (format: docs/scenes.md) and validates it.
/// Throws `std::invalid_argument("sphfem::scene: <JSON pointer> must <rule> (got <value>)")`
/// for unknown keys, wrong types, missing required keys or values out of range.
[[nodiscard]] inline Scene parse_scene(const nlohmann::json& j) {
  using namespace json_detail;
  const ObjectReader o(j, "",
                       {"dimension", "name", "description", "tank", "water", "plates", "solids", "gravity", "dx",
                        "numerics", "coupling", "probes", "output", "quick"});
  Scene s;
  if (const json* d = o.find("dimension")) {
    const long long dim = integer(*d, "/dimension", "2 or 3");
    if (dim != 2 && dim != 3) bad("/dimension", "be 2 or 3", show(*d));
    s.dimension = static_cast<int>(dim);
  }
  const bool three = s.dimension == 3;
  s.name = o.string_or("name", s.name);
  s.description = o.string_or("description", s.description);
  if (three) {
    s.tank = tank_3d(o.need("tank", R"(an object {"width", "depth", "height"})"), "/tank");
    const char* blocks = R"(a list of blocks [{"x0", "y0", "z0", "width", "depth", "height"}, ...])";
    const json& w = o.need("water", blocks);
    array(w, "/water", blocks);
    s.water.clear();
    for (std::size_t k = 0; k < w.size(); ++k) {
      const std::string p = "/water/" + std::to_string(k);
      s.water.push_back(box(ObjectReader(w[k], p, {"x0", "y0", "z0", "width", "depth", "height"})));
    }
    if (const json* p = o.find("plates")) {
      array(*p, "/plates", "a list of plate objects");
      for (std::size_t k = 0; k < p->size(); ++k) s.plates.push_back(plate_3d((*p)[k], "/plates/" + std::to_string(k)));
    }
    o.forbid("solids", only_2d);
    if (const json* g = o.find("gravity")) {
      const std::vector<double> c = coordinates(*g, "/gravity", 3);
      s.gravity = {c[0], c[2]};
      s.gravity_depth = c[1];
    }
  } else {
    s.tank = tank(o.need("tank", R"(an object {"width", "height"})"), "/tank");
    const json& w = o.need("water", R"(a list of blocks [{"x0", "y0", "width", "height"}, ...])");
    array(w, "/water", R"(a list of blocks [{"x0", "y0", "width", "height"}, ...])");
    s.water.clear();
    for (std::size_t k = 0; k < w.size(); ++k) s.water.push_back(rect(w[k], "/water/" + std::to_string(k)));
    if (const json* p = o.find("plates")) {
      array(*p, "/plates", "a list of plate objects");
      for (std::size_t k = 0; k < p->size(); ++k) s.plates.push_back(plate((*p)[k], "/plates/" + std::to_string(k)));
    }
    if (const json* so = o.find("solids")) {
      array(*so, "/solids", R"(a list of solids [{"vertices": [[x, y], ...]} or {"x0", "y0", "width", "height"}, ...])");
      for (std::size_t k = 0; k < so->size(); ++k) s.solids.push_back(solid((*so)[k], "/solids/" + std::to_string(k)));
    }
    if (const json* g = o.find("gravity")) s.gravity = point(*g, "/gravity");
  }
  s.dx = o.num("dx", "> 0 in m (the particle spacing)");
  if (const json* n = o.find("numerics")) s.numerics = numerics(*n, "/numerics");
  if (const json* c = o.find("coupling")) {
    const ObjectReader co(*c, "/coupling", {"type", "radius_over_dx", "max_iterations", "kick"});
    s.coupling.type = co.enum_or<CouplingType>("type", s.coupling.type);
    s.coupling.radius_over_dx = co.num("radius_over_dx", "in (0, 2]", s.coupling.radius_over_dx);
    s.coupling.max_iterations =
        static_cast<int>(co.integer_or("max_iterations", "in [1, 1000]", s.coupling.max_iterations));
    s.coupling.kick = co.enum_or<ContactKickType>("kick", s.coupling.kick);
  }
  if (const json* p = o.find("probes")) s.probes = probes(*p, "/probes", s.dimension);
  if (const json* out = o.find("output")) {
    const ObjectReader oo(*out, "/output", {"frames_per_second", "fluid_folder", "structure_folder"});
    s.output.frames_per_second = oo.num("frames_per_second", ">= 0", s.output.frames_per_second);
    s.output.fluid_folder = oo.string_or("fluid_folder", s.output.fluid_folder);
    s.output.structure_folder = oo.string_or("structure_folder", s.output.structure_folder);
  }
  if (const json* q = o.find("quick")) {
    const ObjectReader qo(*q, "/quick", {"dx", "end_time", "dt"});
    if (const json* d = qo.find("dx")) s.quick.dx = number(*d, "/quick/dx", "a number > 0 in m");
    if (const json* d = qo.find("dt")) s.quick.dt = number(*d, "/quick/dt", "a number > 0 in s");
    s.quick.end_time = qo.num("end_time", "> 0 in s", s.quick.end_time);
  }
  validate(s);
  return s;
}

/// Deepest nesting of arrays and objects a scene file may have (the format needs 4).
inline constexpr std::size_t max_json_depth = 32;

namespace json_detail {

/// Follows the parser through the document: the JSON pointer of the current
/// position, the keys seen in each open object, the nesting depth. Refuses a key
/// given twice in one object and nesting deeper than `max_json_depth`, before the
/// value is built (a deep document would otherwise exhaust the stack when printed).
class Tracker {
 public:
  bool operator()(int, json::parse_event_t event, json& parsed) {
    using E = json::parse_event_t;
    switch (event) {
      case E::object_start:
      case E::array_start:
        if (frames_.size() >= max_json_depth)
          bad(pointer(), "nest arrays and objects at most " + std::to_string(max_json_depth) + " deep",
              "deeper nesting");
        frames_.emplace_back();
        frames_.back().object = event == E::object_start;
        break;
      case E::key: {
        Frame& f = frames_.back();
        f.key = parsed.get<std::string>();
        if (std::find(f.keys.begin(), f.keys.end(), f.key) != f.keys.end())
          bad(pointer(), "be given once", "a second \"" + f.key + "\" in the same object");
        f.keys.push_back(f.key);
        break;
      }
      case E::object_end:
      case E::array_end:
        frames_.pop_back();
        element_done();
        break;
      case E::value:
        element_done();
        break;
    }
    return true;
  }

  /// The JSON pointer of the value being read ("" at the top).
  [[nodiscard]] std::string pointer() const {
    std::string p;
    for (const Frame& f : frames_) {
      p.push_back('/');
      p.append(f.object ? token(f.key) : std::to_string(f.index));
    }
    return p;
  }

 private:
  struct Frame {
    bool object = false;
    std::string key;                // current key (objects)
    std::size_t index = 0;          // current element (arrays)
    std::vector<std::string> keys;  // keys seen so far (objects)
  };
  void element_done() {
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().index;
  }
  std::vector<Frame> frames_;
};

}  // namespace json_detail

/// Reads and validates a scene from its text; `origin` names it in messages (a
/// file name) and gives a missing "name" (its stem). JSON with `//` and `/* */`
/// comments is accepted. Throws `std::invalid_argument` when the text is not JSON,
/// nests deeper than `max_json_depth`, gives a key twice in one object, holds a
/// number outside the range of a double (each with the JSON pointer), or breaks a
/// rule of the format (see `parse_scene`). Any byte string gives a `Scene` or that
/// exception (tests/fuzz/scene_fuzz.cpp).
[[nodiscard]] inline Scene parse_scene_text(const std::string& text, const std::filesystem::path& origin) {
  nlohmann::json j;
  json_detail::Tracker tracker;
  try {
    j = nlohmann::json::parse(text, std::ref(tracker), /*allow_exceptions=*/true, /*ignore_comments=*/true);
  } catch (const nlohmann::json::out_of_range& e) {
    // The lexer's number overflow (a literal beyond ±1.8e308).
    invalid("scene", tracker.pointer().empty() ? origin.string() : tracker.pointer(),
            "be a number in the range of a double", e.what());
  } catch (const nlohmann::json::exception& e) {
    invalid("scene", origin.string(),
            sphfem::detail::cat("be valid JSON (near ", tracker.pointer().empty() ? "the top" : tracker.pointer(), ")"),
            e.what());
  }
  if (j.is_object() && !j.contains("name")) j["name"] = origin.stem().string();
  return parse_scene(j);
}

/// Reads and validates a scene file (`parse_scene_text` of its contents). Throws
/// `std::invalid_argument` when the file cannot be read, and as `parse_scene_text`.
[[nodiscard]] inline Scene load_scene(const std::filesystem::path& file) {
  std::ifstream is(file, std::ios::binary);
  if (!is) invalid("scene", "file", "be a readable JSON file", file.string());
  std::ostringstream text;
  text << is.rdbuf();
  if (!is && !is.eof()) invalid("scene", "file", "be a readable JSON file", file.string());
  return parse_scene_text(text.str(), file);
}

/// The whole scene as JSON, every field written out (defaults included), in the
/// format `parse_scene` reads: `parse_scene(to_json(s)) == s` for a valid scene
/// (fields that do not belong to the chosen variant, e.g. `theta` of a Newmark
/// scheme, are not written).
[[nodiscard]] inline nlohmann::json to_json(const Scene& s) {
  using nlohmann::json;
  using namespace json_detail;
  json j;
  j["name"] = s.name;
  j["description"] = s.description;
  json speeds = json::object();
  for (const Edge e : {Edge::bottom, Edge::right, Edge::top, Edge::left})
    speeds[to_string(e)] = s.tank.wall_speed[static_cast<std::size_t>(e)];
  j["tank"] = {{"width", s.tank.width},
               {"height", s.tank.height},
               {"walls", edges_json(s.tank.walls)},
               {"no_slip", edges_json(s.tank.no_slip)},
               {"wall_speed", speeds},
               {"periodic_x", s.tank.periodic_x},
               {"structure_walls", s.tank.structure_walls}};
  if (s.tank.moves())
    j["tank"]["motion"] = {{"amplitude", {s.tank.motion_amplitude[0], s.tank.motion_amplitude[1]}},
                           {"omega", s.tank.motion_omega},
                           {"phase", s.tank.motion_phase}};
  j["water"] = json::array();
  for (const Rect& w : s.water)
    j["water"].push_back({{"x0", w.x0}, {"y0", w.y0}, {"width", w.width}, {"height", w.height}});
  j["solids"] = json::array();
  for (const Solid& so : s.solids) {
    json v = json::array();
    for (const Point& q : so.vertices) v.push_back({q[0], q[1]});
    json entry = {{"vertices", v}, {"no_slip", so.no_slip}};
    if (so.moves()) {
      json offsets = json::array();
      for (const Point& d : so.offsets) offsets.push_back({d[0], d[1]});
      entry["motion"] = {{"times", so.times}, {"offsets", offsets}, {"amplitude", {so.amplitude[0], so.amplitude[1]}},
                         {"omega", so.omega}, {"phase", so.phase}};
    }
    j["solids"].push_back(entry);
  }
  j["plates"] = json::array();
  for (const Plate& p : s.plates)
    j["plates"].push_back({{"name", p.name},
                           {"x0", p.shape.x0},
                           {"y0", p.shape.y0},
                           {"width", p.shape.width},
                           {"height", p.shape.height},
                           {"clamped", edges_json(p.clamped)},
                           {"material", {{"E", p.material.E}, {"nu", p.material.nu}, {"rho", p.material.rho}}},
                           {"damping", damping_json(p.damping)},
                           {"element", to_string(p.element)},
                           {"divisions", {p.nx, p.ny}},
                           {"plane", to_string(p.plane)}});
  j["gravity"] = {s.gravity[0], s.gravity[1]};
  if (s.dimension == 3) {
    // The 3-D form: boxes and points in the 3-D coordinates (z up), no 2-D-only keys.
    auto box_json = [](const Rect& r) {
      return json{{"x0", r.x0}, {"y0", r.depth0}, {"z0", r.y0}, {"width", r.width}, {"depth", r.depth}, {"height", r.height}};
    };
    j = json{{"dimension", 3}, {"name", s.name}, {"description", s.description}};
    j["tank"] = {{"width", s.tank.width}, {"depth", s.tank.depth}, {"height", s.tank.height},
                 {"walls", edges_json(s.tank.walls)}, {"structure_walls", s.tank.structure_walls}};
    j["water"] = json::array();
    for (const Rect& w : s.water) j["water"].push_back(box_json(w));
    j["plates"] = json::array();
    for (const Plate& p : s.plates) {
      json e = box_json(p.shape);
      e["name"] = p.name;
      e["clamped"] = edges_json(p.clamped);
      e["material"] = {{"E", p.material.E}, {"nu", p.material.nu}, {"rho", p.material.rho}};
      e["damping"] = damping_json(p.damping);
      e["element"] = to_string_3d(p.element);
      e["divisions"] = {p.nx, p.nd, p.ny};
      e["hold_depth"] = p.hold_depth;
      j["plates"].push_back(e);
    }
    j["gravity"] = {s.gravity[0], s.gravity_depth, s.gravity[1]};
  }
  j["dx"] = s.dx;
  const Numerics& n = s.numerics;
  json eos{{"type", to_string(n.eos.type)}, {"rho0", n.eos.rho0}};
  if (n.eos.type == EosType::tait) eos["gamma"] = n.eos.gamma;
  eos["c0"] = n.eos.c0 ? json(*n.eos.c0) : json("auto");
  json st{{"type", to_string(n.structure.type)}, {"substeps", n.structure.substeps}};
  if (n.structure.type == StructureIntegrator::wilson) st["theta"] = n.structure.theta;
  if (n.structure.type == StructureIntegrator::newmark) {
    st["gamma"] = n.structure.gamma;
    st["beta"] = n.structure.beta;
  }
  j["numerics"] = {{"kernel", to_string(n.kernel)},
                   {"h_over_dx", n.h_over_dx},
                   {"eos", eos},
                   {"viscosity", n.viscosity == ViscosityModel::monaghan
                                     ? json{{"model", "monaghan"}, {"alpha", n.alpha}, {"beta", n.beta}}
                                     : json{{"model", "laminar"}, {"nu", n.nu}}},
                   {"xsph_eps", n.xsph_eps},
                   {"delta", n.delta},
                   {"fluid_integrator", to_string(n.fluid_integrator)},
                   {"wall_model", to_string(n.wall_model)},
                   {"structure", st},
                   {"dt", n.dt ? json(*n.dt) : json("adaptive")},
                   {"cfl", n.cfl},
                   {"end_time", n.end_time}};
  j["coupling"] = {{"type", to_string(s.coupling.type)},
                   {"radius_over_dx", s.coupling.radius_over_dx},
                   {"max_iterations", s.coupling.max_iterations},
                   {"kick", to_string(s.coupling.kick)}};
  json pr = json::array();
  for (std::size_t k = 0; k < s.probes.pressure.size(); ++k) {
    const Point& q = s.probes.pressure[k];
    pr.push_back(s.dimension == 3 ? json{q[0], s.probes.pressure_depth[k], q[1]} : json{q[0], q[1]});
  }
  const PressureSensor& ps = s.probes.sensor;
  j["probes"] = {{"pressure", pr},
                 {"sensor",
                  {{"diameter", ps.diameter},
                   {"face_points", ps.face_points},
                   {"min_support", ps.min_support},
                   {"time_average", ps.time_average},
                   {"tension", to_string(ps.tension)}}},
                 {"plate_tip", s.probes.plate_tip},
                 {"surge_front", s.probes.surge_front},
                 {"water_gauges", s.probes.water_gauges},
                 {"rate_hz", s.probes.rate_hz}};
  j["output"] = {{"frames_per_second", s.output.frames_per_second},
                 {"fluid_folder", s.output.fluid_folder},
                 {"structure_folder", s.output.structure_folder}};
  j["quick"] = {{"end_time", s.quick.end_time}};
  if (s.quick.dx) j["quick"]["dx"] = *s.quick.dx;
  if (s.quick.dt) j["quick"]["dt"] = *s.quick.dt;
  return j;
}

}  // namespace sphfem::scenes
