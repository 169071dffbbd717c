// Example 07: the stability map. Where does each configuration stop being stable,
// and does that edge sit where theory puts it? Run `07_stability_map --help`.
//
//   fluid      kernel × integrator × Courant number × sound speed × viscosity α,
//              on a small hydrostatic tank and a small dam break
//   structure  central difference: measured edge vs 2/ω_max (× ζ × E, cantilever
//              and rubber plate); Wilson-θ: θ × Δt/T_min map vs the critical ωΔt;
//              the nonlinear rubber plate under the paper's 50 N tip load
//   coupled    Δt × E × ζ × impact speed × plate density × dx/element size, and the
//              added-mass edge (plate density) per structural integrator, Δt and speed
// A run is unstable when its energy grows beyond what the loads put in, a value
// goes non-finite, or a particle ends a step deeper than 0.5 dx inside the plate.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <sphfem/contact.hpp>
#include <sphfem/contact/stability.hpp>
#include <sphfem/fem.hpp>
#include <sphfem/fem/stability.hpp>
#include <sphfem/io/atomic_file.hpp>
#include <sphfem/scenes/paper.hpp>
#include <sphfem/sph.hpp>
#include <sphfem/sph/stability.hpp>

#include "../common/cli.hpp"

namespace fs = std::filesystem;
using namespace sphfem;
using S = Space2d;
using V = S::Vector;
using VectorX = Eigen::VectorXd;
using Eas = fem::Q4Eas<S>;

namespace {

struct Options {
  fs::path out = "out/07_stability_map";
  bool quick = false;
  bool long_runs = false;
  std::string part = "all";  // fluid | structure | coupled | all
  int threads = 0;
  double paper_dx = 0.01;  // spacing of the 5 s paper scene (--long), m
  double tank_dx = 0.01;   // spacing of the 10 s tank (--long), m
  double tank_end = 10.0;  // length of the tank run (--long), s
  std::string tank_variant = "all";  // leapfrog | verlet | delta | all
  bool fluid_reduced = false;        // fluid sweep over α ∈ {0.02, 1}, c0 × 1 only
};

/// Reads the command line (CLI11: --help, types, ranges). Returns the exit status
/// when the program should stop here (0 after --help, non-zero after a bad option).
std::optional<int> parse(int argc, char** argv, Options& o) {
  CLI::App app{"The stability map: where each configuration stops being stable, against theory. By default the\n"
               "full sweep (CSV in OUT, PNG maps through plot_stability.py)."};
  app.option_defaults()->always_capture_default();
  app.add_flag("--quick", o.quick,
               "the checks ctest runs (< 60 s): central-difference edge vs 2/omega_max, Wilson-theta edge vs "
               "theory, fluid edge above the default Courant number; exits 1 on a miss");
  app.add_flag("--long", o.long_runs, "the long runs instead: 10 s hydrostatic tank, 5 s coarse paper scene");
  app.add_option("--part", o.part, "one part of the sweep (fluid, structure, coupled), or of --long (tank, paper)")
      ->check(CLI::IsMember({"all", "fluid", "structure", "coupled", "tank", "paper"}));
  app.add_option("--out", o.out, "output folder");
  app.add_option("--threads", o.threads, "OpenMP threads (0: OpenMP's default)")->check(CLI::Range(0, 4096));
  app.add_option("--paper-dx", o.paper_dx, "particle spacing of the 5 s paper scene (--long), m")
      ->check(examples::above(0, 0.05));
  app.add_option("--tank-dx", o.tank_dx, "particle spacing of the long tank run (--long), m")
      ->check(examples::above(0, 0.05));
  app.add_option("--tank-end", o.tank_end, "length of the tank run (--long), s")->check(examples::above(0, 1e4));
  app.add_option("--tank-variant", o.tank_variant, "fluid scheme(s) of the long tank run (--long)")
      ->check(CLI::IsMember({"all", "leapfrog", "verlet", "delta"}));
  app.add_flag("--fluid-reduced", o.fluid_reduced, "fluid sweep over alpha in {0.02, 1}, c0 x 1 only");
  CLI11_PARSE(app, argc, argv);
  return std::nullopt;
}

// A CSV table with text and number cells, written atomically (complete or absent).
struct Cell {
  std::string text;
  Cell(const std::string& v) : text(v) {}  // NOLINT: implicit on purpose (row literals)
  Cell(const char* v) : text(v) {}         // NOLINT
  Cell(double v) {                         // NOLINT
    std::ostringstream os;
    os.precision(10);
    os << v;
    text = os.str();
  }
};

class Table {
 public:
  explicit Table(std::vector<std::string> columns) : columns_(std::move(columns)) {}
  void add_row(std::vector<Cell> row) {
    if (row.size() != columns_.size()) throw std::logic_error("07_stability_map: row width mismatch");
    rows_.push_back(std::move(row));
  }
  [[nodiscard]] double at(std::size_t r, std::size_t c) const { return std::stod(rows_.at(r).at(c).text); }
  void write(const fs::path& path) const {
    io::write_atomically(path, [&](std::ostream& os) {
      for (std::size_t c = 0; c < columns_.size(); ++c) os << (c ? "," : "") << columns_[c];
      os << '\n';
      for (const auto& r : rows_) {
        for (std::size_t c = 0; c < r.size(); ++c) os << (c ? "," : "") << r[c].text;
        os << '\n';
      }
    });
  }

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<Cell>> rows_;
};

double wall_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ============================================================ fluid =====

struct FluidCase {
  std::string scene;       // "tank" or "dam"
  std::string kernel;      // "cubic" or "wendland"
  std::string integrator;  // "leapfrog" or "verlet"
  double alpha = 1;        // artificial viscosity α
  double c0_factor = 1;    // c0 / (10 √(2 g H))
  double dx = 0.01;        // m
  double end_time = 0.2;   // s
};

struct FluidOutcome {
  bool stable = true;
  std::string reason;      // empty when stable
  long long steps = 0;
  double time = 0;
  double growth = 0;       // max energy growth / releasable energy
  double vmax = 0;         // max |v| seen, m/s
  double dt = 0;           // s
  double cfl_limit = 0;    // h/(c0 + v_ff), s (C = 1)
  double mass_drift = 0;   // |M(t) - M(0)| / M(0)
  Index lost = 0;          // particles outside the tank at the end
  double wall = 0;
};

// One run at Courant number `courant` = Δt (c₀ + v_ff)/h.
template <class K, class I>
FluidOutcome run_fluid(const FluidCase& c, double courant) {
  const double g = 9.81, dx = c.dx;
  const bool tank = c.scene == "tank";
  const double H = tank ? 0.2 : 0.4;
  const Box<S> column = tank ? Box<S>{V(0, 0), V(0.2, 0.2)} : Box<S>{V(0, 0), V(0.2, 0.4)};
  const Box<S> box = tank ? Box<S>{V(0, 0), V(0.2, 0.3)} : Box<S>{V(0, 0), V(0.8, 0.6)};
  const sph::Tait eos{.rho0 = 1000, .c0 = c.c0_factor * sph::default_sound_speed(g, H), .gamma = 7};
  sph::FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g), .tank = {.box = box}};
  using F = sph::Fluid<S, K, sph::Tait, sph::Monaghan, sph::XSPH, sph::NoDiffusion, I>;
  F fluid(sph::water_block(column, dx, eos, g), params, eos, sph::Monaghan{.alpha = c.alpha, .beta = 0.2},
          sph::XSPH{.eps = 0.05}, sph::NoDiffusion{}, K{}, I{});
  FluidOutcome o;
  const auto t0 = std::chrono::steady_clock::now();
  const double vff = sph::free_fall_speed(fluid);
  o.cfl_limit = params.h / (eos.c0 + vff);
  o.dt = courant * o.cfl_limit;
  const double m0 = fluid.total_mass();
  sph::FluidMonitor<F> mon(fluid);
  try {
    while (fluid.time() < c.end_time) mon.step(fluid, o.dt);
  } catch (const std::runtime_error& e) {
    o.stable = false;
    o.reason = e.what();
  }
  o.steps = fluid.step_count();
  o.time = fluid.time();
  o.growth = mon.max_growth();
  o.vmax = mon.max_speed();
  o.mass_drift = std::abs(fluid.total_mass() - m0) / m0;
  const auto x = fluid.particles().x();
  for (Index i = 0; i < x.cols(); ++i)
    if (!box.contains(x.col(i))) ++o.lost;
  o.wall = wall_since(t0);
  return o;
}

using FluidRunner = std::function<FluidOutcome(const FluidCase&, double)>;

FluidRunner fluid_runner(const std::string& kernel, const std::string& integrator) {
  using Cubic = sph::CubicSpline<S>;
  using Wend = sph::WendlandC2<S>;
  if (kernel == "cubic" && integrator == "leapfrog") return run_fluid<Cubic, sph::LeapFrog>;
  if (kernel == "cubic" && integrator == "verlet") return run_fluid<Cubic, sph::Verlet<S>>;
  if (kernel == "wendland" && integrator == "leapfrog") return run_fluid<Wend, sph::LeapFrog>;
  return run_fluid<Wend, sph::Verlet<S>>;
}

std::string first_words(const std::string& s, std::size_t n = 160) {
  std::string r = s.substr(0, n);
  std::replace(r.begin(), r.end(), ',', ';');
  std::replace(r.begin(), r.end(), '\n', ' ');
  return r;
}

struct Edge {
  double stable = 0, unstable = 0;  // largest stable and smallest unstable parameter found
  [[nodiscard]] double mid() const { return std::isfinite(unstable) ? 0.5 * (stable + unstable) : stable; }
};

// Grid then bisection of a monotone stable -> unstable parameter.
template <class Run>
Edge find_edge(const std::vector<double>& grid, int bisections, Run&& unstable_at) {
  Edge e{0, std::numeric_limits<double>::infinity()};
  for (double p : grid) {
    if (unstable_at(p)) {
      e.unstable = p;
      break;
    }
    e.stable = p;
  }
  if (!std::isfinite(e.unstable)) return e;
  for (int k = 0; k < bisections; ++k) {
    const double m = 0.5 * (e.stable + e.unstable);
    (unstable_at(m) ? e.unstable : e.stable) = m;
  }
  // Below the whole grid: halve on (up to 2⁻⁵ of the first point) until a stable value is found.
  for (int k = 0; k < 5 && e.stable == 0; ++k) {
    const double m = 0.5 * e.unstable;
    (unstable_at(m) ? e.unstable : e.stable) = m;
  }
  return e;
}

int fluid_sweep(const Options& o, bool quick) {
  Table runs({"scene", "dx", "kernel", "integrator", "alpha", "c0_factor", "courant", "dt_s", "cfl_limit_s", "stable",
                      "steps", "t_s", "energy_growth", "vmax_m_s", "mass_drift", "lost", "wall_s"});
  Table edges({"scene", "dx", "kernel", "integrator", "alpha", "c0_factor", "c0_m_s", "courant_stable",
                       "courant_unstable", "dt_edge_s", "cfl_limit_s"});
  std::vector<std::string> reasons;
  int failures = 0;
  // (scene, dx): the coarse scenes carry the whole product of options; the finer
  // tank (dx = 0.01 m, 400 particles) the baseline options, to show the edge does
  // not move with resolution.
  struct Scene {
    std::string name;
    double dx;
    bool baseline_only;
  };
  const std::vector<Scene> scenes = quick ? std::vector<Scene>{{"tank", 0.02, false}}
                                          : std::vector<Scene>{{"tank", 0.02, false}, {"dam", 0.02, false},
                                                               {"tank", 0.01, true}};
  const std::vector<std::string> kernels = quick ? std::vector<std::string>{"cubic"} : std::vector<std::string>{"cubic", "wendland"};
  const std::vector<std::string> integrators =
      quick ? std::vector<std::string>{"leapfrog"} : std::vector<std::string>{"leapfrog", "verlet"};
  const std::vector<double> alphas = quick ? std::vector<double>{1.0}
                                     : o.fluid_reduced ? std::vector<double>{0.02, 1.0}
                                                       : std::vector<double>{0.02, 0.1, 1.0, 3.0};
  const std::vector<double> c0s = quick || o.fluid_reduced ? std::vector<double>{1.0} : std::vector<double>{0.5, 1.0, 2.0};
  const std::vector<double> grid = {0.25, 0.35, 0.45, 0.6, 0.8, 1.0, 1.5, 2.0};
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& scn : scenes)
    for (const auto& k : kernels)
      for (const auto& it : integrators)
        for (double a : alphas)
          for (double c0f : c0s) {
            if (scn.baseline_only && (a != 1.0 || c0f != 1.0)) continue;
            const std::string& sc = scn.name;
            const FluidRunner run = fluid_runner(k, it);
            FluidCase c{.scene = sc, .kernel = k, .integrator = it, .alpha = a, .c0_factor = c0f,
                        .dx = scn.dx, .end_time = sc == "tank" ? 0.1 : 0.2};
            double cfl = 0;
            const Edge e = find_edge(grid, 3, [&](double courant) {
              const FluidOutcome r = run(c, courant);
              cfl = r.cfl_limit;
              runs.add_row({sc, scn.dx, k, it, a, c0f, courant, r.dt, r.cfl_limit, r.stable ? 1.0 : 0.0,
                            static_cast<double>(r.steps), r.time, r.growth, r.vmax, r.mass_drift,
                            static_cast<double>(r.lost), r.wall});
              if (!r.stable) reasons.push_back(first_words(r.reason, 400));
              if (r.stable && (r.mass_drift != 0 || r.lost != 0)) ++failures;
              return !r.stable;
            });
            const double c0 = c0f * sph::default_sound_speed(9.81, sc == "tank" ? 0.2 : 0.4);
            edges.add_row({sc, scn.dx, k, it, a, c0f, c0, e.stable, e.unstable, e.mid() * cfl, cfl});
            std::printf("  fluid %-4s dx %-4g %-8s %-8s alpha %-4g c0 x%-3g: stable up to C = %.3g, unstable from %.3g (%.0f s)\n",
                        sc.c_str(), scn.dx, k.c_str(), it.c_str(), a, c0f, e.stable, e.unstable, wall_since(t0));
            std::fflush(stdout);
          }
  runs.write(o.out / "fluid_runs.csv");
  edges.write(o.out / "fluid_edges.csv");
  if (!reasons.empty()) std::printf("  example of a stopped run: %s\n", reasons.front().c_str());
  if (quick) {
    // The default Courant number 0.25 must be safely inside the measured edge, and
    // the run just outside must have been stopped by the monitor with advice.
    const double edge = edges.at(0, 7);
    const bool ok = edge >= 0.25 && std::isfinite(edges.at(0, 8)) && !reasons.empty() &&
                    reasons.front().find("use an adaptive step") != std::string::npos;
    std::printf("quick check: hydrostatic tank stable up to C = %.3g (default 0.25), unstable from %.3g: %s\n", edge,
                edges.at(0, 8), ok ? "ok" : "FAILED");
    if (!ok) ++failures;
  }
  if (failures) std::printf("fluid sweep: %d failure(s) (mass drift, lost particles or a missed quick check)\n", failures);
  return failures;
}

// ========================================================= structure =====

// The paper's plate on its own (base at the origin) with the swept E, density and mesh.
fem::Structure<S, Eas> rubber_plate(double E, double rho, Index nx, Index ny, bool nonlinear) {
  scenes::Plate spec = scenes::paper_plate();
  spec.shape.x0 = 0;
  spec.material.E = E;
  spec.material.rho = rho;
  spec.nx = nx;
  spec.ny = ny;
  const fem::Rectangle<S> r = scenes::plate_rectangle<S>(spec);
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::bottom));
  return {fem::make_rectangle(r), scenes::plate_material<S>(spec), c, {.nonlinear = nonlinear, .lumped_mass = true}};
}

fem::Structure<S, Eas> cantilever(double E) {
  const double L = 1, h = 0.02;
  fem::Rectangle<S> r{.origin = V(0, -h / 2), .width = L, .height = h, .nx = 50, .ny = 2};
  fem::Constraints<S> c;
  c.clamp(r.edge_nodes(fem::Edge::left));
  return {fem::make_rectangle(r), {.E = E, .nu = 0.3, .rho = 1000, .plane = fem::Plane::stress}, c,
          {.nonlinear = false, .lumped_mass = true}};
}

// Amplitude growth of a free vibration from a small random displacement: the
// largest |u| over the last tenth of the run over the largest |u| of the tenth
// before the middle (so a start transient does not count); infinity on a
// non-finite state or an amplitude beyond 1e8 × the start.
template <class Solver>
double amplitude_growth(Solver& s, double dt, int steps) {
  s.set_state(1e-6 * VectorX::Random(s.num_dofs()), VectorX::Zero(s.num_dofs()));
  const double u0 = s.displacement().cwiseAbs().maxCoeff();
  double mid = 0, end = 0;
  const VectorX zero = VectorX::Zero(s.num_dofs());
  try {
    for (int n = 0; n < steps; ++n) {
      s.step(dt, zero);
      const double a = s.displacement().cwiseAbs().maxCoeff();
      if (!(a < 1e8 * u0)) return std::numeric_limits<double>::infinity();
      if (n >= 4 * steps / 10 && n < 5 * steps / 10) mid = std::max(mid, a);
      if (n >= 9 * steps / 10) end = std::max(end, a);
    }
  } catch (const std::runtime_error&) {
    return std::numeric_limits<double>::infinity();
  }
  return end / mid;
}

int structure_sweep(const Options& o, bool quick) {
  int failures = 0;
  const auto t0 = std::chrono::steady_clock::now();
  // ---- central difference: measured edge / (2/ω_max) -------------------------
  Table cd({"structure", "E_Pa", "zeta", "omega_max", "element_bound", "limit_s", "edge_stable",
                    "edge_unstable", "edge_over_limit"});
  struct Body {
    std::string name;
    std::function<fem::Structure<S, Eas>(double)> make;
  };
  const std::vector<Body> bodies = {
      {"rubber_plate", [](double E) { return rubber_plate(E, 1300, 4, 30, false); }},
      {"cantilever", [](double E) { return cantilever(E); }}};
  const std::vector<double> Es = quick ? std::vector<double>{5e6} : std::vector<double>{1e5, 5e6, 2e8, 7e10};
  const std::vector<double> zetas = quick ? std::vector<double>{0.0} : std::vector<double>{0.0, 0.05, 0.25};
  for (const Body& b : bodies) {
    if (quick && b.name != "rubber_plate") continue;
    for (double E : Es)
      for (double z : zetas) {
        const auto st = b.make(E);
        const double wmax = st.max_frequency();
        const double bound = fem::element_frequency_bound(st).omega;
        const double limit = 2 / wmax;
        const int steps = z > 0 ? 6000 : 3000;
        const Edge e = find_edge({0.9, 0.95, 0.98, 1.0, 1.02, 1.05, 1.1, 1.2}, 6, [&](double f) {
          fem::Solver<S, Eas, fem::CentralDifference, fem::RayleighModal> s(st, {}, fem::RayleighModal{.zeta = z});
          return amplitude_growth(s, f * limit, steps) > 2;
        });
        cd.add_row({b.name, E, z, wmax, bound, limit, e.stable, e.unstable, e.mid()});
        std::printf("  central difference %-12s E %-8g zeta %-4g: edge %.4f x 2/omega_max (bound/omega_max %.3f) (%.0f s)\n",
                    b.name.c_str(), E, z, e.mid(), bound / wmax, wall_since(t0));
        std::fflush(stdout);
        if (z == 0 && std::abs(e.mid() - 1) > 0.02) ++failures;
        if (z == 0 && quick)
          std::printf("quick check: measured central-difference edge %.4f x 2/omega_max (within 2 %%): %s\n", e.mid(),
                      std::abs(e.mid() - 1) <= 0.02 ? "ok" : "FAILED");
      }
  }
  cd.write(o.out / "central_difference_edges.csv");

  // ---- Wilson-θ map: θ × Δt/T_min --------------------------------------------
  Table wil({"theta", "dt_over_Tmin", "growth", "stable", "theory_stable"});
  Table wedge({"theta", "theory_dt_over_Tmin", "measured_stable", "measured_unstable"});
  const auto plate = rubber_plate(5e6, 1300, 2, 10, false);
  const double wmax = plate.max_frequency(), Tmin = 2 * std::numbers::pi / wmax;
  const std::vector<double> thetas =
      quick ? std::vector<double>{1.2} : std::vector<double>{1.0, 1.1, 1.2, 1.3, 1.33, 1.35, 1.366, 1.37, 1.42, 1.5, 2.0};
  std::vector<double> ratios;
  for (int k = 0; k <= (quick ? 0 : 24); ++k) ratios.push_back(std::pow(10.0, -1.0 + 3.0 * k / 24));
  for (double th : thetas) {
    const double wc = fem::wilson_critical_omega_dt(th);
    const double theory = wc / (2 * std::numbers::pi);
    auto unstable_at = [&](double r) {
      fem::Solver<S, Eas, fem::WilsonTheta, fem::RayleighModal> s(plate, fem::WilsonTheta{.theta = th}, {});
      const double gr = amplitude_growth(s, r * Tmin, 1000);
      const bool bad = gr > 2;
      wil.add_row({th, r, std::min(gr, 1e300), bad ? 0.0 : 1.0, r <= theory ? 1.0 : 0.0});
      return bad;
    };
    Edge e{0, std::numeric_limits<double>::infinity()};
    if (!quick) {
      for (double r : ratios) {
        const bool bad = unstable_at(r);
        if (!bad && !std::isfinite(e.unstable)) e.stable = r;
        if (bad && !std::isfinite(e.unstable)) e.unstable = r;
      }
    }
    if (std::isfinite(theory)) {
      // Refine around theory: bisection between 0.5 and 2 × the theoretical edge.
      Edge b = find_edge({0.5 * theory, 0.9 * theory, 1.1 * theory, 2 * theory}, 6, unstable_at);
      e = b;
    }
    wedge.add_row({th, theory, e.stable, e.unstable});
    std::printf("  Wilson theta %-5g: theory edge dt/T_min = %.4g, measured stable %.4g, unstable %.4g\n", th, theory,
                e.stable, e.unstable);
    // (θ = 1.366 has a finite edge beyond the grid's Δt/T_min = 100: not a miss.)
    if (std::isfinite(theory) && std::isfinite(e.unstable) && std::abs(e.mid() / theory - 1) > 0.05) {
      ++failures;
      std::printf("  -> Wilson-theta edge off theory by %.1f %%\n", 100 * (e.mid() / theory - 1));
    }
    if (quick)
      std::printf("quick check: Wilson theta %.3g measured edge %.4g vs theory %.4g dt/T_min (within 5 %%): %s\n", th,
                  e.mid(), theory, std::abs(e.mid() / theory - 1) <= 0.05 ? "ok" : "FAILED");
  }
  // θ = 1.42 bounded at Δt/T_min = 100.
  {
    fem::Solver<S, Eas, fem::WilsonTheta, fem::RayleighModal> s(plate, fem::WilsonTheta{}, {});
    const double gr = amplitude_growth(s, 100 * Tmin, 400);
    std::printf("%s Wilson theta 1.42 at dt/T_min = 100: amplitude growth %.3g: %s\n", quick ? "quick check:" : " ", gr,
                gr <= 1 ? "ok" : "FAILED");
    if (!(gr <= 1)) ++failures;
  }
  wil.write(o.out / "wilson_map.csv");
  wedge.write(o.out / "wilson_edges.csv");
  if (quick) return failures;

  // ---- nonlinear rubber plate, the paper's 50 N tip load ------------------------
  Table nl({"integrator", "zeta", "dt_over_Tmin", "dt_s", "stable", "max_excess", "steps", "reason"});
  const auto nplate = rubber_plate(5e6, 1300, 4, 30, true);
  const double T1 = 2 * std::numbers::pi / nplate.natural_frequencies(1)[0];
  const double Tn = 2 * std::numbers::pi / nplate.max_frequency();
  const Index tip = nplate.mesh().nearest_node(V(0.01, 0.1));
  VectorX f = VectorX::Zero(nplate.num_dofs());
  nplate.add_point_load(f, tip, V(50, 0));
  auto nl_run = [&](auto integrator, const std::string& name, double z, double r) {
    using I = decltype(integrator);
    fem::Solver<S, Eas, I, fem::RayleighModal> s(nplate, integrator, fem::RayleighModal{.zeta = z});
    s.set_load(f);
    const double dt = r * Tn;
    const long long steps = std::min<long long>(20000, static_cast<long long>(std::ceil(1.0 * T1 / dt)));
    fem::StructureMonitor<decltype(s)> mon(s, dt);
    std::string reason;
    long long n = 0;
    try {
      for (; n < steps; ++n) mon.step(s, f);
    } catch (const std::runtime_error& e) {
      reason = first_words(e.what(), 300);
    }
    nl.add_row({name, z, r, dt, reason.empty() ? 1.0 : 0.0, mon.max_excess(), static_cast<double>(n), reason});
    std::printf("  nonlinear plate %-18s zeta %-4g dt/T_min %-6g: %s (excess %.2g %%)\n", name.c_str(), z, r,
                reason.empty() ? "bounded" : "stopped", 100 * mon.max_excess());
    std::fflush(stdout);
  };
  for (double z : {0.0, 0.12})
    for (double r : {0.5, 0.9, 1.1, 2.0, 5.0, 20.0, 100.0}) {
      if (r < 1.5) nl_run(fem::CentralDifference{}, "central_difference", z, r * 2 / (2 * std::numbers::pi));
      nl_run(fem::WilsonTheta{}, "wilson_1.42", z, r);
      nl_run(fem::WilsonTheta{.theta = 1.2}, "wilson_1.2", z, r);
      nl_run(fem::Newmark{}, "newmark_average", z, r);
    }
  nl.write(o.out / "nonlinear_plate.csv");
  std::printf("  structure sweep done (%.0f s)\n", wall_since(t0));
  return failures;
}

// =========================================================== coupled =====

using CFluid = sph::Fluid<S>;
using CPlate = fem::Solver<S, Eas, fem::WilsonTheta, fem::RayleighModal>;
using Coupled = contact::CoupledSystem<CFluid, CPlate>;

struct CoupledCase {
  double courant = 0.25;  // Δt (c0 + v)/h
  double E = 5e6;         // Pa
  double zeta = 0.12;
  double speed = 1.0;     // impact speed, m/s
  double rho_s = 1300;    // plate density, kg/m³
  double dx_over_element = 1.0;  // particle spacing / element length along the plate
  double dx = 0.02;
  double end_time = 0.08;
  std::string integrator = "wilson";  // wilson (θ = 1.42) | newmark (average acceleration)
};

struct CoupledOutcome {
  bool stable = true;
  std::string reason;
  long long steps = 0;
  double time = 0, dt = 0, max_penetration_dx = 0, added_mass_ratio = 0, energy_excess = 0, wall = 0;
};

constexpr double coupled_thickness = 0.02, coupled_depth = 0.1, coupled_span = 0.4;
// ρ_f L/(ρ_s t) of the scene below, L = min(depth, span/π).
double coupled_ratio(double rho_s) {
  return contact::added_mass(1000, std::min(coupled_depth, coupled_span / std::numbers::pi), rho_s, coupled_thickness)
      .ratio();
}

// A block of water (0.2 × 0.1 m) moving down at `speed` onto a plate 0.4 m long and
// 0.02 m thick clamped at both ends; contact::CoupledMonitor watches the energy
// (fluid + structure, 5 % of the releasable energy) and check_penetration the depth.
template <class I>
CoupledOutcome run_coupled(const CoupledCase& c, I integrator) {
  using Plate = fem::Solver<S, Eas, I, fem::RayleighModal>;
  using System = contact::CoupledSystem<CFluid, Plate>;
  const double g = 9.81, dx = c.dx, thick = coupled_thickness, span = coupled_span;
  const double H = coupled_depth, gap = 0.5 * dx;
  const sph::Tait eos{.rho0 = 1000, .c0 = std::max(sph::default_sound_speed(g, H), 10 * c.speed), .gamma = 7};
  sph::FluidParams<S> fp{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g),
                         .tank = {.box = Box<S>{V(0, -3 * thick), V(span, 0.6)}}};
  sph::Particles<S> pa;
  sph::append_water_block(pa, Box<S>{V(0.1, gap), V(0.3, gap + H)}, dx, eos, g, gap + H);
  for (Index i = 0; i < pa.size(); ++i) pa.v()(1, i) = -c.speed;
  CFluid fluid(std::move(pa), fp, eos);
  const Index nx = std::max<Index>(2, static_cast<Index>(std::lround(span / (dx / c.dx_over_element))));
  fem::Rectangle<S> r{.origin = V(0, -thick), .width = span, .height = thick, .nx = nx, .ny = 2};
  fem::Constraints<S> cons;
  cons.clamp(r.edge_nodes(fem::Edge::left)).clamp(r.edge_nodes(fem::Edge::right));
  fem::Structure<S, Eas> st(fem::make_rectangle(r), {.E = c.E, .nu = 0.3, .rho = c.rho_s}, cons);
  Plate plate(std::move(st), integrator, fem::RayleighModal{.zeta = c.zeta});
  System sys(fluid, plate);
  sys.set_structure_load(plate.structure().body_force(V(0, -g)));
  CoupledOutcome o;
  const auto t0 = std::chrono::steady_clock::now();
  o.added_mass_ratio = coupled_ratio(c.rho_s);
  o.dt = c.courant * fp.h / (eos.c0 + c.speed + std::sqrt(2 * g * H));
  contact::CoupledMonitor<System> monitor(sys, {.added_mass_ratio = o.added_mass_ratio});
  try {
    while (fluid.time() < c.end_time) {
      const auto rec = monitor.step(sys, o.dt);
      o.max_penetration_dx = std::max(o.max_penetration_dx, rec.max_penetration / dx);
      contact::check_penetration(rec, dx, {}, static_cast<double>(fluid.max_speed()));
    }
  } catch (const std::runtime_error& e) {
    o.stable = false;
    o.reason = first_words(e.what(), 300);
  }
  o.energy_excess = monitor.max_excess();
  o.steps = fluid.step_count();
  o.time = fluid.time();
  o.wall = wall_since(t0);
  return o;
}

CoupledOutcome run_coupled(const CoupledCase& c) {
  if (c.integrator == "newmark") return run_coupled(c, fem::Newmark{});
  return run_coupled(c, fem::WilsonTheta{});
}

int coupled_sweep(const Options& o, bool quick) {
  Table runs({"integrator", "courant", "E_Pa", "zeta", "speed_m_s", "rho_s", "dx_over_element", "added_mass_ratio",
              "dt_s", "stable", "max_penetration_dx", "energy_excess", "steps", "wall_s", "reason"});
  Table edges({"integrator", "courant", "speed_m_s", "ratio_stable", "ratio_unstable", "excess_at_stable",
               "excess_at_unstable", "reason"});
  const auto t0 = std::chrono::steady_clock::now();
  int failures = 0;
  auto add = [&](const CoupledCase& c) {
    const CoupledOutcome r = run_coupled(c);
    runs.add_row({c.integrator, c.courant, c.E, c.zeta, c.speed, c.rho_s, c.dx_over_element, r.added_mass_ratio, r.dt,
                  r.stable ? 1.0 : 0.0, r.max_penetration_dx, r.energy_excess, static_cast<double>(r.steps), r.wall,
                  r.reason});
    std::printf("  coupled %-7s C %-4g E %-7g zeta %-4g v %-3g rho_s %-5g dx/el %-4g (added mass %.3g): %s, deepest %.3g dx (%.0f s)%s%s\n",
                c.integrator.c_str(), c.courant, c.E, c.zeta, c.speed, c.rho_s, c.dx_over_element, r.added_mass_ratio,
                r.stable ? "bounded" : "STOPPED", r.max_penetration_dx, wall_since(t0), r.stable ? "" : ": ",
                r.stable ? "" : r.reason.substr(0, 160).c_str());
    std::fflush(stdout);
    return r;
  };
  if (quick) {
    const CoupledOutcome r = add({.courant = 0.25, .speed = 1.0, .end_time = 0.03});
    const bool ok = r.stable && r.max_penetration_dx < 0.5;
    std::printf("quick check: coupled impact at 1 m/s stays bounded, deepest particle %.3g dx (< 0.5): %s\n",
                r.max_penetration_dx, ok ? "ok" : "FAILED");
    return ok ? 0 : 1;
  }
  for (double C : {0.25, 0.5, 1.0, 1.5})
    for (double v : {0.0, 1.0, 3.0}) add({.courant = C, .speed = v});
  for (double E : {1e5, 5e6, 1e8})
    for (double z : {0.0, 0.12}) add({.courant = 0.5, .E = E, .zeta = z, .speed = 3.0});
  for (double rho : {10.0, 100.0, 1300.0})
    for (double C : {0.25, 1.0}) add({.courant = C, .speed = 1.0, .rho_s = rho});
  for (double de : {0.5, 1.0, 2.0, 4.0}) add({.courant = 0.5, .speed = 3.0, .dx_over_element = de});
  // The added-mass edge: the lightest plate (largest ρ_f L/(ρ_s t)) that stays within
  // the energy budget, per structural integrator, step and impact speed.
  const std::vector<double> ratios = {2, 3.85, 5, 7, 10, 15, 25, 50, 100, 250, 500, 1000, 2000};
  for (const std::string integ : {"wilson", "newmark"})
    for (double C : {0.1, 0.25, 1.0})
      for (double v : {1.0, 3.0}) {
        std::map<double, CoupledOutcome> seen;
        const Edge e = find_edge(ratios, 3, [&](double ratio) {
          const double rho = coupled_ratio(1.0) / ratio;  // the ratio is ∝ 1/ρ_s
          const CoupledOutcome r = add({.courant = C, .speed = v, .rho_s = rho, .integrator = integ});
          seen[ratio] = r;
          return !r.stable;
        });
        const auto at = [&](double p) { return seen.count(p) ? seen[p] : CoupledOutcome{}; };
        edges.add_row({integ, C, v, e.stable, e.unstable, at(e.stable).energy_excess,
                       std::isfinite(e.unstable) ? at(e.unstable).energy_excess : 0.0,
                       std::isfinite(e.unstable) ? at(e.unstable).reason.substr(0, 200) : std::string()});
        std::printf("  added-mass edge %-7s C %-4g v %-3g: within the budget up to ratio %.4g, beyond it from %.4g\n",
                    integ.c_str(), C, v, e.stable, e.unstable);
      }
  runs.write(o.out / "coupled_runs.csv");
  edges.write(o.out / "coupled_edges.csv");
  return failures;
}

// ========================================================= long runs =====

int long_runs(const Options& o) {
  // extra: tank: time the energy first rose 5 % above the start (-1: never); paper scene: tip displacement, m.
  Table drift({"run", "t_s", "energy_J", "energy_drift", "mass_drift", "lost", "vmax_m_s", "extra"});
  // 10 s hydrostatic tank (0.2 × 0.2 m water, dx = --tank-dx, adaptive CFL 0.25),
  // with leap-frog (the default), Verlet, and leap-frog + δ-SPH (δ = 0.1). The
  // monitor's tolerance is widened to 100 % so the drift is recorded, not cut.
  if (o.part != "paper") {
    auto tank_run = [&](auto integrator, auto diffusion, const std::string& name) {
      using I = decltype(integrator);
      using Dd = decltype(diffusion);
      using F = sph::Fluid<S, sph::CubicSpline<S>, sph::Tait, sph::Monaghan, sph::XSPH, Dd, I>;
      const double g = 9.81, dx = o.tank_dx;
      const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(g, 0.2), .gamma = 7};
      const Box<S> box{V(0, 0), V(0.2, 0.3)};
      sph::FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g), .tank = {.box = box}};
      F fluid(sph::water_block(Box<S>{V(0, 0), V(0.2, 0.2)}, dx, eos, g), params, eos, sph::Monaghan{},
              sph::XSPH{}, diffusion, sph::CubicSpline<S>{}, integrator);
      sph::FluidMonitor<F> mon(fluid, {.energy_tolerance = 1.0, .every = 20});
      const double m0 = fluid.total_mass(), e0 = sph::fluid_energy(fluid).total();
      const Index n0 = fluid.particles().size();
      const auto t0 = std::chrono::steady_clock::now();
      double next = 0, first5 = -1;
      std::string stop;
      try {
        while (fluid.time() < o.tank_end) {
          mon.step(fluid, fluid.stable_dt());
          const bool sample = fluid.time() >= next;
          if (fluid.step_count() % 20 == 0 || sample) {
            const double e = sph::fluid_energy(fluid).total();
            if (first5 < 0 && (e - e0) / mon.energy_scale() > 0.05) first5 = fluid.time();
            if (sample) {
              next += 0.25;
              const auto x = fluid.particles().x();
              Index lost = 0;
              for (Index i = 0; i < x.cols(); ++i)
                if (!box.contains(x.col(i))) ++lost;
              drift.add_row({name, fluid.time(), e, (e - e0) / mon.energy_scale(), (fluid.total_mass() - m0) / m0,
                             static_cast<double>(lost + (n0 - fluid.particles().size())), fluid.max_speed(), first5});
              std::printf("  %s t = %.2f s: energy drift %.3e of the releasable %.4g J, mass drift %.1e, |v|max %.3g m/s (%.0f s)\n",
                          name.c_str(), fluid.time(), (e - e0) / mon.energy_scale(), mon.energy_scale(),
                          (fluid.total_mass() - m0) / m0, static_cast<double>(fluid.max_speed()), wall_since(t0));
              std::fflush(stdout);
            }
          }
        }
      } catch (const std::runtime_error& e) {
        stop = e.what();
        std::printf("  %s stopped: %s\n", name.c_str(), stop.c_str());
      }
      std::printf("  %s: energy first 5 %% above the start at t = %g s (-1: never), %s\n", name.c_str(), first5,
                  stop.empty() ? "bounded to the end" : "stopped by the monitor");
    };
    if (o.tank_variant == "all" || o.tank_variant == "leapfrog") tank_run(sph::LeapFrog{}, sph::NoDiffusion{}, "tank_leapfrog");
    if (o.tank_variant == "all" || o.tank_variant == "verlet") tank_run(sph::Verlet<S>{}, sph::NoDiffusion{}, "tank_verlet");
    if (o.tank_variant == "all" || o.tank_variant == "delta") tank_run(sph::LeapFrog{}, sph::DeltaSph{.delta = 0.1}, "tank_leapfrog_delta");
  }
  // 5 s paper scene, coarse: dx = --paper-dx (0.01 m), 10 mm plate (4 × 30), ζ = 12 %, Wilson-θ 1.42.
  if (o.part != "tank") {
    const double g = 9.81, dx = o.paper_dx;
    const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(g, 0.4), .gamma = 7};
    const Box<S> box{V(0, 0), V(0.8, 0.6)};
    sph::FluidParams<S> fp{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g), .tank = {.box = box}};
    CFluid fluid(sph::water_block(Box<S>{V(0, 0), V(0.2, 0.4)}, dx, eos, g), fp, eos);
    const scenes::Plate spec = scenes::paper_plate();
    const fem::Rectangle<S> r = scenes::plate_rectangle<S>(spec);
    fem::Constraints<S> cons;
    cons.clamp(r.edge_nodes(fem::Edge::bottom));
    fem::Structure<S, Eas> st(fem::make_rectangle(r), scenes::plate_material<S>(spec), cons);
    CPlate plate(std::move(st), fem::WilsonTheta{}, scenes::plate_damping(spec));
    Coupled sys(fluid, plate);
    sys.set_structure_load(plate.structure().body_force(V(0, -g)));
    const double m0 = fluid.total_mass();
    const Index n0 = fluid.particles().size();
    const Index tip = plate.nearest_node(V(0.4, 0.1));
    const double dt = 0.25 * fp.h / (eos.c0 + std::sqrt(2 * g * 0.4));
    auto total = [&] {
      const fem::Energy e = plate.energy();
      return sph::fluid_energy(fluid).total() + e.kinetic + e.strain + e.dissipated;
    };
    const double e0 = total();
    const double scale = 1000 * g * 0.2 * 0.4 * 0.2;  // potential energy of the column above its lowest layer
    double worst_pen = 0, next = 0;
    const auto t0 = std::chrono::steady_clock::now();
    while (fluid.time() < 5.0) {
      const auto rec = sys.step(dt);
      worst_pen = std::max(worst_pen, rec.max_penetration / dx);
      contact::check_penetration(rec, dx);
      if (fluid.time() >= next) {
        next += 0.25;
        const auto x = fluid.particles().x();
        Index lost = 0;
        for (Index i = 0; i < x.cols(); ++i)
          if (!box.contains(x.col(i))) ++lost;
        const double e = total();
        drift.add_row({"paper_scene_5s", fluid.time(), e, (e - e0) / scale, (fluid.total_mass() - m0) / m0,
                       static_cast<double>(lost + (n0 - fluid.particles().size())), fluid.max_speed(),
                       plate.node_displacement(tip).x()});
        std::printf("  paper scene t = %.2f s: energy (incl. dissipated) drift %.3e of %.4g J, mass drift %.1e, "
                    "deepest %.3g dx, tip %.4g m (%.0f s)\n",
                    fluid.time(), (e - e0) / scale, scale, (fluid.total_mass() - m0) / m0, worst_pen,
                    plate.node_displacement(tip).x(), wall_since(t0));
        std::fflush(stdout);
      }
    }
  }
  drift.write(o.out / (o.part == "all" ? std::string("long_runs.csv")
                                         : "long_runs_" + o.part + (o.part == "tank" ? "_" + o.tank_variant : "") + ".csv"));
  return 0;
}

}  // namespace

int main(int argc, char** argv) try {
  Options o;
  if (const auto status = parse(argc, argv, o)) return *status;
  if (o.threads > 0) set_num_threads(o.threads);
  fs::create_directories(o.out);
  const auto t0 = std::chrono::steady_clock::now();
  int failures = 0;
  if (o.long_runs) {
    failures += long_runs(o);
  } else {
    if (o.part == "all" || o.part == "structure") failures += structure_sweep(o, o.quick);
    if (o.part == "all" || o.part == "fluid") failures += fluid_sweep(o, o.quick);
    if (o.part == "all" || o.part == "coupled") failures += coupled_sweep(o, o.quick);
    if (!o.quick) {
      const fs::path script = fs::path(SPHFEM_SOURCE_DIR) / "examples/07_stability_map/plot_stability.py";
      const std::string cmd = "/usr/bin/python3 \"" + script.string() + "\" \"" + o.out.string() + "\"";
      if (std::system(cmd.c_str()) != 0) std::printf("warning: %s failed; the CSV files are complete\n", cmd.c_str());
    }
  }
  std::printf("07_stability_map: %s in %.1f s, %d failure(s)\n", o.quick ? "quick checks" : "done", wall_since(t0),
              failures);
  return failures == 0 ? 0 : 1;
} catch (const std::exception& e) {
  std::cerr << e.what() << "\n";
  return 1;
}
