// Example 06: speed against accuracy. Runs a grid of choices (resolution, kernel,
// fluid integrator, CFL number, structural integrator and time step, element and
// mesh) on problems with a known answer and records error and cost of each run:
//
//   dam_break    surge front and column height vs Martin & Moyce (1952)
//   tank         bottom pressure of a settled hydrostatic tank vs rho g H
//   cantilever   static tip deflection vs the elasticity solution 0.0089
//   vibration    first period of a slender cantilever vs Euler-Bernoulli
//
// Writes tradeoff.csv (one row per run) to --out and, optionally, plots it with
// plot_tradeoff.py (a failing plot only warns). --quick runs a tiny grid and
// exits 1 unless each problem's error falls as its resolution rises (the observed
// convergence order is printed). Run `06_tradeoff --help` for the options.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <sphfem/contact.hpp>
#include <sphfem/fem.hpp>
#include <sphfem/io/atomic_file.hpp>
#include <sphfem/scenes/build.hpp>
#include <sphfem/scenes/paper.hpp>
#include <sphfem/scenes/scene.hpp>
#include <sphfem/sph.hpp>

#include "../common/cli.hpp"

namespace fs = std::filesystem;
using namespace sphfem;
using S = Space2d;
using V = S::Vector;
using VectorX = Eigen::VectorXd;

namespace {

constexpr double kG = 9.81;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Options {
  fs::path out = "out/06_tradeoff";
  bool quick = false;
  int threads = 1;
  std::string only;  // run one problem only ("" = all)
  double tank_time = 0.3;  // s, length of each tank run
  bool plot = true;
};

/// One run: what was chosen and what it cost.
struct Record {
  std::string problem = {}, kernel = {}, integrator = {}, element = {};
  double resolution = 0;  // a/dx, H/dx, elements through the depth, or steps per period
  double cfl = 0;         // CFL number (fluid) or dt/T (structure); 0 = not applicable
  long long size = 0;     // particles or dofs
  long long steps = 0;
  double particle_steps = 0;
  double wall_s = 0, cpu_s = 0;
  double error = kNaN;    // the problem's main relative error
  double error2 = kNaN;   // second error (dam break: column height)
  std::string note = {};
};

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Times `f` (which fills the record's physics) and catches a blow-up.
void timed(Record& r, const std::function<void(Record&)>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpu_seconds();
  try {
    f(r);
  } catch (const std::runtime_error& e) {
    r.error = r.error2 = kNaN;
    r.note = "unstable";
    std::cerr << "  (run failed: " << e.what() << ")\n";
  }
  r.cpu_s = cpu_seconds() - c0;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("  %-10s %-8s %-9s %-9s res %-5g cfl %-6g n %-7lld steps %-7lld err %-9.4g err2 %-9.4g cpu %.2f s %s\n",
              r.problem.c_str(), r.kernel.c_str(), r.integrator.c_str(), r.element.c_str(), r.resolution, r.cfl, r.size,
              r.steps, r.error, r.error2, r.cpu_s, r.note.c_str());
  std::fflush(stdout);
}

/// Two-column CSV with a header line.
std::vector<std::pair<double, double>> read_pairs(const std::string& name) {
  std::ifstream in(fs::path(SPHFEM_DATA_DIR) / name);
  if (!in) throw std::runtime_error("06_tradeoff: cannot read " + name + " from " SPHFEM_DATA_DIR);
  std::vector<std::pair<double, double>> d;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    double a, b;
    char comma;
    if (ls >> a >> comma >> b) d.emplace_back(a, b);
  }
  return d;
}

/// Mean relative deviation of a sampled curve (t, y) from reference points (T, Y)
/// with T in [t.front(), t_max], by linear interpolation.
double mean_rel_dev(const std::vector<double>& t, const std::vector<double>& y,
                    const std::vector<std::pair<double, double>>& ref, double t_max) {
  double sum = 0;
  int count = 0;
  for (const auto& [T, Y] : ref) {
    if (T > t_max || T < t.front() || T > t.back()) continue;
    for (std::size_t k = 1; k < t.size(); ++k)
      if (t[k] >= T) {
        const double yk = y[k - 1] + (y[k] - y[k - 1]) * (T - t[k - 1]) / (t[k] - t[k - 1]);
        sum += std::abs(yk - Y) / Y;
        ++count;
        break;
      }
  }
  return count ? sum / count : kNaN;
}

// ---- fluid problems --------------------------------------------------------------
template <class K>
const char* kernel_name() {
  if constexpr (std::is_same_v<K, sph::CubicSpline<S>>) return "cubic";
  else if constexpr (std::is_same_v<K, sph::WendlandC2<S>>) return "wendland";
  else return "quintic";
}
template <class I>
const char* integrator_name() {
  if constexpr (std::is_same_v<I, sph::LeapFrog>) return "leapfrog";
  else return "verlet";
}

/// Dam break: column a × 2a (a = 0.1 m) in a 5a × 3a tank, h = 1.33 dx, Monaghan
/// α = 1, β = 0.2, XSPH 0.05, adaptive Δt with the given CFL number, until T = 3.
/// Error: mean relative deviation of the front Z(T) (T <= 3) and of the column
/// height H(τ) (τ <= 2.1) from Martin & Moyce.
template <class K, class I>
Record dam_break(double a_over_dx, double cfl) {
  Record r{.problem = "dam_break", .kernel = kernel_name<K>(), .integrator = integrator_name<I>(), .element = "-",
           .resolution = a_over_dx, .cfl = cfl};
  timed(r, [&](Record& rec) {
    const double a = 0.1, dx = a / a_over_dx;
    const double t_scale = std::sqrt(2 * kG / a);  // T = t √(2g/a)
    const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(kG, 2 * a), .gamma = 7};
    sph::FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -kG),
                               .tank = {.box = Box<S>{V(0, 0), V(5 * a, 3 * a)}}, .cfl = cfl};
    sph::Fluid<S, K, sph::Tait, sph::Monaghan, sph::XSPH, sph::NoDiffusion, I> fluid(
        sph::water_block(Box<S>{V(0, 0), V(a, 2 * a)}, dx, eos, kG), params, eos, sph::Monaghan{.alpha = 1, .beta = 0.2},
        sph::XSPH{.eps = 0.05}, sph::NoDiffusion{}, K{}, I{});
    rec.size = fluid.particles().size();
    const double end = 3.0 / t_scale;
    std::vector<double> tt, front, height;
    double next = 0;
    auto sample = [&] {
      const sph::Probes probes(fluid);
      tt.push_back(fluid.time());
      front.push_back(probes.surge_front(0.0, 2 * dx) / a);
      height.push_back(probes.water_height_at(V(dx, 0), dx) / (2 * a));
    };
    while (fluid.time() < end) {
      if (fluid.time() >= next) sample(), next += end / 300;
      fluid.step_adaptive();
    }
    sample();
    rec.steps = fluid.step_count();
    rec.particle_steps = static_cast<double>(rec.steps) * static_cast<double>(rec.size);
    std::vector<double> T(tt.size()), tau(tt.size());
    for (std::size_t k = 0; k < tt.size(); ++k) T[k] = tt[k] * t_scale, tau[k] = tt[k] * std::sqrt(kG / a);
    rec.error = mean_rel_dev(T, front, read_pairs("martin_moyce_1952_front.csv"), 3.0);
    rec.error2 = mean_rel_dev(tau, height, read_pairs("martin_moyce_1952_height.csv"), 2.1);
  });
  return r;
}

/// Hydrostatic tank: water H × 2H (H = 0.1 m) at rest in a closed-bottom tank,
/// initialised hydrostatically, run for `end` s (default 0.3 s: about 10 acoustic periods 4H/c₀);
/// error: |mean bottom pressure over the second half − ρ₀gH| / ρ₀gH, the pressure
/// read at mid-floor as a wall transducer (Shepard interpolation).
template <class K, class I>
Record tank(double h_over_dx, double cfl, double end) {
  Record r{.problem = "tank", .kernel = kernel_name<K>(), .integrator = integrator_name<I>(), .element = "-",
           .resolution = h_over_dx, .cfl = cfl};
  timed(r, [&](Record& rec) {
    const double H = 0.1, W = 2 * H, dx = H / h_over_dx;
    const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(kG, H), .gamma = 7};
    sph::FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -kG),
                               .tank = {.box = Box<S>{V(0, 0), V(W, 2 * H)}}, .cfl = cfl};
    sph::Fluid<S, K, sph::Tait, sph::Monaghan, sph::XSPH, sph::NoDiffusion, I> fluid(
        sph::water_block(Box<S>{V(0, 0), V(W, H)}, dx, eos, kG), params, eos, sph::Monaghan{.alpha = 1, .beta = 0.2},
        sph::XSPH{.eps = 0.05}, sph::NoDiffusion{}, K{}, I{});
    rec.size = fluid.particles().size();
    double sum = 0;
    int count = 0;
    double next = end / 2;
    while (fluid.time() < end) {
      fluid.step_adaptive();
      if (fluid.time() >= next) {
        sum += sph::Probes(fluid).pressure_at(V(W / 2, 0));
        ++count;
        next += end / 200;
      }
    }
    rec.steps = fluid.step_count();
    rec.particle_steps = static_cast<double>(rec.steps) * static_cast<double>(rec.size);
    const double ref = eos.rho0 * kG * H;
    rec.error = std::abs(sum / count - ref) / ref;
  });
  return r;
}

// ---- structure problems ------------------------------------------------------------
/// Cantilever 48 × 12, clamped at x = 0, parabolic shear P = 1000 at x = 48,
/// E = 3e7, ν = 0.3, plane stress, linear; mesh 4k × k. Error vs δ = 0.0089.
template <class E>
Record cantilever(Index k, const char* name) {
  Record r{.problem = "cantilever", .kernel = "-", .integrator = "static", .element = name,
           .resolution = static_cast<double>(k)};
  timed(r, [&](Record& rec) {
    const double L = 48, D = 12, P = 1000, I = D * D * D / 12;
    fem::Rectangle<S> rect{.origin = {0, -D / 2}, .width = L, .height = D, .nx = 4 * k, .ny = k};
    fem::Constraints<S> c;
    c.clamp(rect.edge_nodes(fem::Edge::left));
    fem::Structure<S, E> s(fem::make_rectangle(rect), {.E = 3e7, .nu = 0.3, .rho = 1, .plane = fem::Plane::stress}, c,
                           {.nonlinear = false});
    VectorX f = VectorX::Zero(s.num_dofs());
    s.add_edge_traction(f, rect.edge_nodes(fem::Edge::right),
                        [&](const V& x) { return V(0, P / (2 * I) * (D * D / 4 - x.y() * x.y())); });
    const VectorX u = s.solve_static(f);
    rec.size = s.num_dofs();
    rec.steps = 1;
    rec.error = std::abs(u[2 * s.mesh().nearest_node({L, 0}) + 1] - 0.0089) / 0.0089;
  });
  return r;
}

/// Free vibration of a slender cantilever (L = 1, depth 0.02 m, E = 1e7, ρ = 1000,
/// plane stress, linear, Q4Eas 25k × k) released from its first mode shape; the
/// first period from upward zero crossings of the tip over two periods,
/// against Euler-Bernoulli T₁ = 2π L² / (1.875104² √(EI/ρA)). `per_period` steps
/// per T₁ for the implicit schemes; central difference runs at `cd_fraction` of its
/// stability limit 2/ω_max instead.
template <class I>
Record vibration(const char* name, double per_period, Index k, double cd_fraction = 0.9) {
  Record r{.problem = "vibration", .kernel = "-", .integrator = name, .element = "Q4Eas", .resolution = per_period};
  timed(r, [&](Record& rec) {
    const double L = 1, d = 0.02, E = 1e7, rho = 1000;
    fem::Rectangle<S> rect{.origin = {0, -d / 2}, .width = L, .height = d, .nx = 25 * k, .ny = k};
    fem::Constraints<S> c;
    c.clamp(rect.edge_nodes(fem::Edge::left));
    constexpr bool explicit_scheme = I::explicit_scheme;
    fem::Structure<S, fem::Q4Eas<S>> s(fem::make_rectangle(rect), {.E = E, .nu = 0.3, .rho = rho, .plane = fem::Plane::stress},
                                       c, {.nonlinear = false, .lumped_mass = explicit_scheme});
    const double T1 = 2 * std::numbers::pi * L * L / (1.875104 * 1.875104 * std::sqrt(E * d * d * d / 12 / (rho * d)));
    double dt = T1 / per_period;
    if constexpr (explicit_scheme) {
      dt = cd_fraction * 2 / s.max_frequency();
      rec.resolution = T1 / dt;
      rec.note = "dt = " + std::to_string(cd_fraction) + " x 2/omega_max";
    }
    rec.cfl = dt / T1;
    // Start in the first mode shape of the mesh (tip 5e-5 m, at rest), so no
    // higher mode rides on the signal: Wilson-θ would overshoot on their initial
    // displacement at large dt, and their ripple would shift the zero crossings.
    Eigen::MatrixXd modes;
    (void)s.natural_frequencies(1, &modes);
    const Index tip = s.mesh().nearest_node({L, 0});
    VectorX u0 = s.expand(modes.col(0), s.prescribed());
    u0 *= 5e-5 / u0[2 * tip + 1];
    rec.size = s.num_dofs();
    fem::Solver<S, fem::Q4Eas<S>, I, fem::NoDamping> solver(std::move(s));
    solver.set_state(u0, VectorX::Zero(u0.size()));
    const VectorX zero = VectorX::Zero(u0.size());
    // Upward zero crossings of the tip, s; a crossing counts only after the tip
    // went below -y0/2 (hysteresis against round-off ripple).
    std::vector<double> up;
    const double y0 = u0[2 * tip + 1];
    double prev = y0;
    bool armed = false;
    while (up.size() < 3 && solver.time() < 5 * T1) {
      solver.step(dt, zero);
      const double y = solver.displacement()[2 * tip + 1];
      armed = armed || y < -y0 / 2;
      if (armed && prev < 0 && y >= 0) up.push_back(solver.time() - dt * y / (y - prev)), armed = false;
      prev = y;
    }
    rec.steps = solver.step_count();
    if (up.size() >= 2) rec.error = std::abs((up.back() - up.front()) / static_cast<double>(up.size() - 1) - T1) / T1;
    else rec.note = "no period measured";
  });
  return r;
}

// ---- the paper's plate scene ---------------------------------------------------------

// The paper's 10 mm plate (E = 5 MPa, ζ = 12 % on modes 1, 2; 4 × 30 elements) under the
// 0.2 × 0.4 m column in the 0.8 × 0.6 m tank (docs/scenes.md), Δt = dt, to t = 0.3 s
// (the peak tip displacement comes at 0.27–0.28 s). Fills the peak tip displacement,
// m, into `error` (turned into the error against the finest run by plate_grid).
template <class Element, class Integrator>
Record plate(double dx, double dt, const char* integrator, const char* element) {
  namespace sc = sphfem::scenes;
  Record rec{.problem = "plate", .kernel = "cubic", .integrator = integrator, .element = element,
             .resolution = 0.2 / dx, .cfl = dt};
  timed(rec, [&](Record& r) {
    sc::Scene s;
    s.dx = dx;
    s.plates = {sc::paper_plate()};
    s.numerics.dt = dt;
    s.numerics.end_time = 0.3;
    sc::validate(s);
    const sph::Tait eos{.rho0 = s.numerics.eos.rho0, .c0 = sc::sound_speed(s), .gamma = s.numerics.eos.gamma};
    sph::Fluid<S> fluid(sc::water<S>(s, eos), sc::fluid_params<S>(s), eos);
    sc::PlateMesh<S> pm = sc::plate_mesh<S>(s);
    const std::vector<Index> tip = sc::tip_nodes(s.plates.front(), pm.plates.front());
    fem::Structure<S, Element> st = std::move(pm).template structure<Element>();
    const Eigen::VectorXd omega = st.natural_frequencies(4).template cast<double>();
    const fem::RayleighCoefficients rc = sc::rayleigh_coefficients(s.plates.front().damping, omega);
    using Solver = fem::Solver<S, Element, Integrator, fem::Rayleigh>;
    Solver solver(std::move(st), Integrator{}, fem::Rayleigh{.alpha0 = rc.alpha0, .alpha1 = rc.alpha1});
    contact::CoupledSystem<sph::Fluid<S>, Solver> sys(fluid, solver);
    sys.set_structure_load(solver.structure().body_force(V(0, -kG)));
    double peak = 0;
    while (fluid.time() < 0.3 - 1e-9) {
      (void)sys.step(dt);
      V u = V::Zero();
      for (Index n : tip) u += solver.node_displacement(n);
      peak = std::max(peak, (u / static_cast<double>(tip.size())).norm());
    }
    r.size = fluid.particles().size();
    r.steps = fluid.step_count();
    r.particle_steps = static_cast<double>(r.size) * static_cast<double>(r.steps);
    r.error = peak;
  });
  return rec;
}

// ---- the grids -------------------------------------------------------------------
using Cubic = sph::CubicSpline<S>;
using Wendland = sph::WendlandC2<S>;
using Quintic = sph::QuinticSpline<S>;
using LeapFrog = sph::LeapFrog;
using Verlet = sph::Verlet<S>;

void fluid_grid(const Options& o, std::vector<Record>& rows) {
  const bool all = o.only.empty();
  const std::vector<double> res = o.quick ? std::vector<double>{8, 12, 16} : std::vector<double>{10, 14, 20, 28, 40};
  const std::vector<double> finer{56};  // the cubic/leap-frog reference series goes one level further
  if (all || o.only == "dam_break") {
    for (double q : res) rows.push_back(dam_break<Cubic, LeapFrog>(q, 0.25));
    if (!o.quick) {
      for (double q : finer) rows.push_back(dam_break<Cubic, LeapFrog>(q, 0.25));
      for (double q : res) rows.push_back(dam_break<Wendland, LeapFrog>(q, 0.25));
      for (double q : res) rows.push_back(dam_break<Quintic, LeapFrog>(q, 0.25));
      for (double q : res) rows.push_back(dam_break<Cubic, Verlet>(q, 0.25));
      for (double q : {10.0, 20.0, 40.0}) rows.push_back(dam_break<Cubic, Verlet>(q, 0.1));
      for (double q : {20.0, 40.0})
        for (double cfl : {0.125, 0.5}) rows.push_back(dam_break<Cubic, LeapFrog>(q, cfl));
    }
  }
  if (all || o.only == "tank") {
    for (double q : res) rows.push_back(tank<Cubic, LeapFrog>(q, 0.25, o.tank_time));
    if (!o.quick) {
      for (double q : finer) rows.push_back(tank<Cubic, LeapFrog>(q, 0.25, o.tank_time));
      for (double q : res) rows.push_back(tank<Wendland, LeapFrog>(q, 0.25, o.tank_time));
      for (double q : res) rows.push_back(tank<Quintic, LeapFrog>(q, 0.25, o.tank_time));
      for (double q : {10.0, 20.0, 40.0}) rows.push_back(tank<Cubic, Verlet>(q, 0.25, o.tank_time));
      for (double q : {10.0, 20.0, 40.0}) rows.push_back(tank<Cubic, Verlet>(q, 0.1, o.tank_time));
      for (double cfl : {0.125, 0.5}) rows.push_back(tank<Cubic, LeapFrog>(20, cfl, o.tank_time));
    }
  }
}

void structure_grid(const Options& o, std::vector<Record>& rows) {
  const bool all = o.only.empty();
  if (all || o.only == "cantilever") {
    const std::vector<Index> ks = o.quick ? std::vector<Index>{1, 2, 4} : std::vector<Index>{1, 2, 4, 8, 16};
    for (Index k : ks) rows.push_back(cantilever<fem::Q4Eas<S>>(k, "Q4Eas"));
    for (Index k : ks) rows.push_back(cantilever<fem::Q4<S>>(k, "Q4"));
  }
  if (all || o.only == "vibration") {
    const std::vector<double> per = o.quick ? std::vector<double>{10, 20, 40} : std::vector<double>{5, 10, 20, 40, 80, 160};
    for (double p : per) rows.push_back(vibration<fem::WilsonTheta>("wilson", p, 2));
    for (double p : per) rows.push_back(vibration<fem::Newmark>("newmark", p, 2));
    if (!o.quick) {
      rows.push_back(vibration<fem::CentralDifference>("central", 0, 2, 0.9));
      rows.push_back(vibration<fem::CentralDifference>("central", 0, 2, 0.5));
      for (Index k : {1, 4}) rows.push_back(vibration<fem::WilsonTheta>("wilson", 80, k));
    }
  }
}

// Resolution (a/dx = 20, 28, 40, 57 against the finest, 80 = the paper's dx = 2.5 mm
// … 2 mm: here 2.5 mm), Δt, structural integrator and element on the plate scene; the
// error is the peak tip displacement's deviation from the finest Wilson-θ/Q4Eas run,
// which is kept as the reference row (note "reference", error 0).
void plate_grid(const Options& o, std::vector<Record>& rows) {
  if (o.quick || !(o.only.empty() || o.only == "plate")) return;
  std::vector<Record> p;
  for (double dx : {0.01, 0.007, 0.005, 0.0035}) p.push_back(plate<fem::Q4Eas<S>, fem::WilsonTheta>(dx, 2e-5, "wilson", "Q4Eas"));
  p.push_back(plate<fem::Q4Eas<S>, fem::WilsonTheta>(0.005, 4e-5, "wilson", "Q4Eas"));
  p.push_back(plate<fem::Q4Eas<S>, fem::Newmark>(0.005, 2e-5, "newmark", "Q4Eas"));
  p.push_back(plate<fem::Q4<S>, fem::WilsonTheta>(0.005, 2e-5, "wilson", "Q4"));
  Record ref = plate<fem::Q4Eas<S>, fem::WilsonTheta>(0.0025, 2e-5, "wilson", "Q4Eas");
  const double peak_ref = ref.error;
  for (Record& r : p) {
    r.error2 = r.error;  // the peak itself, m
    r.error = std::abs(r.error - peak_ref) / peak_ref;
  }
  ref.error2 = peak_ref;
  ref.error = 0;
  ref.note = "reference";
  std::printf("  plate: reference peak tip %.4g mm (dx = 2.5 mm)\n", 1e3 * peak_ref);
  rows.insert(rows.end(), p.begin(), p.end());
  rows.push_back(ref);
}

void write_csv(const fs::path& file, const std::vector<Record>& rows) {
  io::write_atomically(file, [&](std::ostream& os) {
    os << "problem,kernel,integrator,element,resolution,cfl,size,steps,particle_steps,wall_s,cpu_s,error,error2,note\n";
    os.precision(6);
    for (const Record& r : rows)
      os << r.problem << ',' << r.kernel << ',' << r.integrator << ',' << r.element << ',' << r.resolution << ','
         << r.cfl << ',' << r.size << ',' << r.steps << ',' << r.particle_steps << ',' << r.wall_s << ',' << r.cpu_s
         << ',' << r.error << ',' << r.error2 << ',' << r.note << '\n';
  });
}

/// Observed order of a run series: least-squares slope of log(error) against
/// log(resolution). Returns NaN with fewer than two finite points.
double observed_order(const std::vector<Record>& rows, const std::function<bool(const Record&)>& pick) {
  std::vector<double> lx, ly;
  for (const Record& r : rows)
    if (pick(r) && std::isfinite(r.error) && r.error > 0) lx.push_back(std::log(r.resolution)), ly.push_back(std::log(r.error));
  if (lx.size() < 2) return kNaN;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double k = static_cast<double>(lx.size());
  for (std::size_t i = 0; i < lx.size(); ++i) sx += lx[i], sy += ly[i], sxx += lx[i] * lx[i], sxy += lx[i] * ly[i];
  return -(k * sxy - sx * sy) / (k * sxx - sx * sx);
}

/// Does the error of the series fall from its coarsest to its finest run, with a
/// positive observed order? Prints the finding.
bool converges(const std::vector<Record>& rows, const char* what, const std::function<bool(const Record&)>& pick) {
  const Record* coarse = nullptr;
  const Record* fine = nullptr;
  for (const Record& r : rows)
    if (pick(r)) {
      if (!coarse || r.resolution < coarse->resolution) coarse = &r;
      if (!fine || r.resolution > fine->resolution) fine = &r;
    }
  if (!coarse || coarse == fine) return true;  // not run
  const double order = observed_order(rows, pick);
  const bool ok = std::isfinite(fine->error) && std::isfinite(coarse->error) && fine->error < coarse->error && order > 0;
  std::printf("%s: error %.3g at resolution %g -> %.3g at %g, observed order %.2f: %s\n", what, coarse->error,
              coarse->resolution, fine->error, fine->resolution, order, ok ? "falls" : "DOES NOT FALL");
  return ok;
}

/// Reads the command line (CLI11: --help, types, ranges). Returns the exit status
/// when the program should stop here (0 after --help, non-zero after a bad option).
std::optional<int> parse(int argc, char** argv, Options& o) {
  CLI::App app{"Speed against accuracy: a grid of resolutions, kernels, integrators, CFL numbers, elements and\n"
               "meshes on problems with a known answer; writes OUT/tradeoff.csv and PNG plots."};
  app.option_defaults()->always_capture_default();
  app.add_flag("--quick", o.quick, "tiny grid (< 1 min); exits 1 unless every error falls as resolution rises");
  app.add_option("--out", o.out, "output folder");
  app.add_option("--threads", o.threads, "OpenMP threads")->check(CLI::Range(1, 4096));
  app.add_option("--only", o.only, "run one problem only (plate: full grid only)")
      ->check(CLI::IsMember({"dam_break", "tank", "cantilever", "vibration", "plate"}));
  bool no_plot = false;
  app.add_flag("--no-plot", no_plot, "do not call plot_tradeoff.py");
  app.add_option("--tank-time", o.tank_time, "length of each tank run, s")->check(examples::above(0, 1e4));
  CLI11_PARSE(app, argc, argv);
  o.plot = !no_plot;
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) try {
  Options o;
  if (const auto status = parse(argc, argv, o)) return *status;
  set_num_threads(o.threads);
  fs::create_directories(o.out);
  std::printf("06_tradeoff: %s grid, %d thread(s); cost = CPU seconds of the process\n", o.quick ? "quick" : "full",
              num_threads());
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Record> rows;
  structure_grid(o, rows);
  fluid_grid(o, rows);
  plate_grid(o, rows);
  write_csv(o.out / "tradeoff.csv", rows);
  std::printf("wrote %s (%zu runs, %.1f s)\n", (o.out / "tradeoff.csv").c_str(), rows.size(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());

  bool ok = true;
  auto series = [](const char* problem, const char* kernel, const char* integrator, const char* element, double cfl) {
    return [=](const Record& r) {
      return r.problem == problem && r.kernel == kernel && r.integrator == integrator && r.element == element &&
             (cfl == 0 || r.cfl == cfl);
    };
  };
  ok &= converges(rows, "cantilever Q4Eas tip deflection vs 0.0089", series("cantilever", "-", "static", "Q4Eas", 0));
  ok &= converges(rows, "cantilever Q4 tip deflection vs 0.0089", series("cantilever", "-", "static", "Q4", 0));
  ok &= converges(rows, "Wilson-theta period vs Euler-Bernoulli (steps per period)", [](const Record& r) {
    return r.problem == "vibration" && r.integrator == "wilson" && r.note.empty() && r.size == 2 * 51 * 3;
  });
  ok &= converges(rows, "tank bottom pressure vs rho g H (H/dx)", series("tank", "cubic", "leapfrog", "-", 0.25));
  ok &= converges(rows, "dam-break front vs Martin & Moyce (a/dx)", series("dam_break", "cubic", "leapfrog", "-", 0.25));
  ok &= converges(rows, "plate peak tip displacement vs the finest run (a/dx)", [](const Record& r) {
    return r.problem == "plate" && r.integrator == "wilson" && r.element == "Q4Eas" && r.cfl == 2e-5 && r.note.empty();
  });

  if (o.plot) {
    const std::string cmd = "/usr/bin/python3 \"" SPHFEM_SOURCE_DIR "/examples/06_tradeoff/plot_tradeoff.py\" \"" +
                            (o.out / "tradeoff.csv").string() + "\" \"" + o.out.string() + "\"";
    if (std::system(cmd.c_str()) != 0) std::cerr << "06_tradeoff: warning: plotting failed (" << cmd << ")\n";
  }
  if (o.quick && !ok) {
    std::cerr << "06_tradeoff: an error does not fall as resolution rises\n";
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::cerr << e.what() << '\n';
  return 1;
}
