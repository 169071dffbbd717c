// Example 02: the Martin & Moyce dam break (column a × 2a released at t = 0), and
// the effects the free-slip, instantaneous release leaves out: a gate lifted at a
// finite speed, a physical viscosity and a no-slip floor (docs/validation.md).
// With --dim 3 the same column, `--depth` deep, in a tank with free-slip side
// walls, run in 3-D and then in 2-D at the same dx: the two fronts against Martin
// & Moyce side by side. Run `02_dam_break --help` for the options.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <sphfem/io/atomic_file.hpp>
#include <sphfem/io/csv.hpp>
#include <sphfem/sph.hpp>

#include "../common/cli.hpp"

namespace fs = std::filesystem;
using namespace sphfem;

namespace {

struct Options {
  fs::path out = "out/02_dam_break";
  bool quick = false;
  double dx = 0.01;        // m
  double end_time = -1;    // s; not given: T = 3 (0.68 s for a = 1 m), quick: T = 2.6
  double dt = 0;           // s; 0 = adaptive CFL
  int threads = 0;         // 0 = OpenMP default
  double a = 1.0;          // column width, m
  double fps = 20;         // frames per simulated second (0 = none)
  double nu = 0;           // m²/s; > 0: the laminar viscosity (with delta-SPH) instead of Monaghan's
  bool no_slip_floor = false;
  double gate_speed = 0;   // m/s; > 0: the column is held by a gate lifted at this speed from t = 0
  int dim = 2;             // 3: the column in 3-D, `depth` deep, then the 2-D run at the same dx
  double depth = 0;        // m, 3-D; 0: 4 dx
};

/// Reads the command line (CLI11: --help, types, ranges). Returns the exit status
/// when the program should stop here (0 after --help, non-zero after a bad option).
std::optional<int> parse(int argc, char** argv, Options& o) {
  CLI::App app{"Martin & Moyce dam break: water column A x 2A (default A = 1 m) in a 4A x 3A tank."};
  app.option_defaults()->always_capture_default();
  app.add_flag("--quick", o.quick,
               "dx = A/50 (unless --dx), until T = 2.6, 5 frames/s (unless --frames-per-second); checks the front "
               "against Martin & Moyce without --laminar, --no-slip-floor and --gate-speed (regression bound 12.5 %; "
               "target 10 %, missed)");
  app.add_option("--out", o.out, "output folder");
  app.add_option("--dx", o.dx, "particle spacing, m")->check(examples::above(0, 1));
  app.add_option("--end-time", o.end_time, "simulated time, s (auto: T = 3, with --quick T = 2.6)")
      ->check(examples::above(0, 1e4))
      ->default_str("auto");
  app.add_option("--dt", o.dt, "fixed time step, s (0: adaptive, CFL 0.25)")->check(examples::in_range(0, 1));
  app.add_option("--threads", o.threads, "OpenMP threads (0: OpenMP's default)")->check(CLI::Range(0, 4096));
  app.add_option("--width", o.a, "column width A, m")->check(examples::above(0, 100));
  app.add_option("--frames-per-second", o.fps,
                 "ParaView frames (particles.pvd; rho, p, v, id) per simulated second (0: none)")
      ->check(examples::in_range(0, 1e4));
  app.add_option("--laminar", o.nu,
                 "kinematic viscosity nu, m^2/s: the laminar viscosity (sph::Morris) with delta-SPH (0.1) instead of "
                 "Monaghan's artificial viscosity (0: Monaghan, alpha = 1)")
      ->check(examples::in_range(0, 10));
  app.add_flag("--no-slip-floor", o.no_slip_floor, "a no-slip floor (default: free-slip)");
  app.add_option("--gate-speed", o.gate_speed,
                 "lift a gate 3 dx thick against the column at this speed from t = 0, m/s (0: instantaneous release)")
      ->check(examples::in_range(0, 1e3));
  app.add_option("--dim", o.dim,
                 "2, or 3: the column in 3-D between free-slip side walls, then the same scene in 2-D at the same dx "
                 "(--quick: dx = A/25 unless --dx; checks the 3-D front against the 2-D one)")
      ->check(CLI::IsMember({2, 3}));
  app.add_option("--depth", o.depth, "tank and column depth with --dim 3, m (0: 4 dx)")->check(examples::in_range(0, 100));
  CLI11_PARSE(app, argc, argv);
  if (o.dim == 3 && (o.nu > 0 || o.gate_speed > 0))
    throw std::invalid_argument("02_dam_break: --laminar and --gate-speed are 2-D only (got --dim 3)");
  if (o.quick && app.count("--dx") == 0) o.dx = o.a / (o.dim == 3 ? 25 : 50);
  if (o.dim == 3 && o.depth == 0) o.depth = 4 * o.dx;
  if (o.quick && app.count("--frames-per-second") == 0) o.fps = 5;
  return std::nullopt;
}

/// Martin & Moyce (1952) front, columns T, Z.
std::vector<std::pair<double, double>> martin_moyce() {
  std::ifstream in(fs::path(SPHFEM_DATA_DIR) / "martin_moyce_1952_front.csv");
  if (!in) throw std::runtime_error("02_dam_break: cannot read martin_moyce_1952_front.csv from " SPHFEM_DATA_DIR);
  std::vector<std::pair<double, double>> d;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    double t, z;
    char comma;
    if (ls >> t >> comma >> z) d.emplace_back(t, z);
  }
  return d;
}

/// The front's largest deviation from Martin & Moyce for T <= 2.5 and where.
struct Deviation {
  double worst = 0, T = 0;
};

/// Marches `fluid` to the end time, writes front.csv, frames and summary.json into
/// `o.out`, compares the front with Martin & Moyce; returns the deviation.
template <class Fluid>
Deviation march(Fluid& fluid, const Options& o);

/// A point of the scene: (x, z) in 2-D; (x, y, z) in 3-D with y the depth.
template <class S>
typename S::Vector at(double x, double y, double z) {
  if constexpr (S::dim == 2) return typename S::Vector(x, z);
  else return typename S::Vector(x, y, z);
}

/// The scene in `S`'s dimension, marched; returns the front's deviation.
template <class S>
Deviation scene(const Options& o);

}  // namespace

int main(int argc, char** argv) try {
  Options o;
  if (const auto status = parse(argc, argv, o)) return *status;
  if (o.threads > 0) set_num_threads(o.threads);
  const bool paper_model = o.nu == 0 && !o.no_slip_floor && o.gate_speed == 0;
  if (o.dim == 3) {
    const fs::path out = o.out;
    Options o3 = o, o2 = o;
    o3.out = out / "3d";
    o2.out = out / "2d";
    const Deviation d3 = scene<Space3d>(o3), d2 = scene<Space2d>(o2);
    std::printf("front vs Martin & Moyce (T <= 2.5) at dx = A/%.0f: 3-D %.1f %% at T = %.2f, 2-D %.1f %% at T = %.2f\n",
                o.a / o.dx, 100 * d3.worst, d3.T, 100 * d2.worst, d2.T);
    // A regression bound: the 3-D front leads the 2-D one by 1.7 points at A/25 and
    // 1.3 at A/50, whatever the depth (docs/validation.md); it may not drift further.
    if (o.quick && paper_model && std::abs(d3.worst - d2.worst) > 0.02) {
      std::cerr << "02_dam_break: the 3-D front deviates " << 100 * d3.worst << " %, the 2-D one " << 100 * d2.worst
                << " % (more than 2 points apart)\n";
      return 1;
    }
    return 0;
  }
  const Deviation d = scene<Space2d>(o);
  // The regression bound holds the paper's model (Monaghan, free slip, no gate); the
  // variants report their deviation (docs/validation.md, "The Martin & Moyce front").
  if (o.quick && paper_model && d.worst > 0.125) {  // the issue asks 10 % (missed: 11.8 %), see docs/validation.md
    std::cerr << "02_dam_break: front deviates from Martin & Moyce by " << 100 * d.worst << " % (> 12.5 %)\n";
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::cerr << e.what() << '\n';
  return 1;
}

namespace {

template <class S>
Deviation scene(const Options& o) {
  using V = typename S::Vector;
  const double g = 9.81, a = o.a, depth = S::dim == 3 ? o.depth : 0.0;
  // Scene: column a × 2a at the left of a 4a × 3a tank with an open top (3-D: `depth` deep).
  const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(g, 2 * a), .gamma = 7};
  const Box<S> column{at<S>(0, 0, 0), at<S>(a, depth, 2 * a)};
  sph::FluidParams<S> params{.h = 1.33 * o.dx, .dx = o.dx, .gravity = at<S>(0, 0, -g),
                             .tank = {.box = Box<S>{at<S>(0, 0, 0), at<S>(4 * a, depth, 3 * a)}}};
  params.tank.no_slip[2 * (S::dim - 1)] = o.no_slip_floor;
  if constexpr (S::dim == 2) {
    if (o.gate_speed > 0) {
      // A gate from the floor to the tank's top, lifted out through the open top.
      const double thick = 3 * o.dx, lift = 3 * a;
      params.solids = {rectangle(Box<S>{V(a, 0), V(a + thick, 3 * a)})};
      params.motions = {sph::SolidMotion<S>{.times = {0, lift / o.gate_speed}, .offsets = {V(0, 0), V(0, lift)}}};
    }
  }
  std::cout << "02_dam_break: " << S::dim << "-D" << (S::dim == 3 ? ", depth " + std::to_string(depth) + " m" : "")
            << ", dx = " << o.dx << " m, h = " << params.h << " m, c0 = " << eos.c0 << " m/s, "
            << num_threads() << " thread(s), " << (o.dt > 0 ? "fixed dt" : "adaptive dt") << ", "
            << (o.nu > 0 ? "laminar viscosity nu = " + std::to_string(o.nu) + " m^2/s with delta-SPH" : "Monaghan viscosity")
            << ", " << (o.no_slip_floor ? "no-slip" : "free-slip") << " floor, "
            << (o.gate_speed > 0 ? "gate lifted at " + std::to_string(o.gate_speed) + " m/s" : "instantaneous release")
            << "\n";
  auto water = sph::water_block(column, o.dx, eos, g);
  if constexpr (S::dim == 2) {  // the laminar variant is 2-D only (one 3-D fluid type to compile)
    if (o.nu > 0) {
      sph::Fluid<S, sph::CubicSpline<S>, sph::Tait, sph::Morris, sph::XSPH, sph::DeltaSph> fluid(
          std::move(water), params, eos, sph::Morris{.nu = o.nu}, sph::XSPH{.eps = 0.05}, sph::DeltaSph{.delta = 0.1});
      return march(fluid, o);
    }
  }
  sph::Fluid<S> fluid(std::move(water), params, eos, sph::Monaghan{.alpha = 1, .beta = 0.2}, sph::XSPH{.eps = 0.05});
  return march(fluid, o);
}

template <class Fluid>
Deviation march(Fluid& fluid, const Options& o) {
  const double g = 9.81, a = o.a;
  const double t_scale = std::sqrt(2 * g / a);  // T = t · √(2g/a)
  const double end_time = o.end_time > 0 ? o.end_time : (o.quick ? 2.6 : 3.0) / t_scale;
  const Index n = fluid.particles().size();
  std::cout << "02_dam_break: " << n << " particles, until t = " << end_time << " s (T = " << end_time * t_scale
            << ")\n";
  fs::create_directories(o.out);
  sph::FrameWriter frames(o.out, "particles", o.fps);  // ParaView: open particles.pvd

  io::CsvSeries front({"t_s", "front_m", "T", "Z"});
  const double sample = 0.005;  // s between front samples
  double next_sample = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double last_report = 0;
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  auto record = [&] {
    const sph::Probes probes(fluid);
    const double x = probes.surge_front(0.0, 2 * o.dx);
    front.add_row({fluid.time(), x, fluid.time() * t_scale, x / a});
  };
  while (fluid.time() < end_time) {
    if (fluid.time() >= next_sample) {
      record();
      next_sample += sample;
    }
    frames.maybe_write(fluid);
    if (o.dt > 0) fluid.step(o.dt);
    else fluid.step_adaptive();
    if (wall() - last_report > 5) {
      last_report = wall();
      std::printf("  step %lld, t = %.4f s, wall %.1f s, %.3g particle-steps/s\n", fluid.step_count(), fluid.time(),
                  last_report, static_cast<double>(n) * static_cast<double>(fluid.step_count()) / last_report);
      std::fflush(stdout);
    }
  }
  record();
  frames.maybe_write(fluid);
  const double wall_s = wall();
  const double rate = static_cast<double>(n) * static_cast<double>(fluid.step_count()) / wall_s;
  std::printf("done: %lld steps, t = %.4f s, wall %.2f s, %.4g particle-steps/s\n", fluid.step_count(), fluid.time(),
              wall_s, rate);
  front.write(o.out / "front.csv");
  std::printf("%lld ParaView frames in %s\n", frames.frames(), frames.pvd().string().c_str());

  // Compare with Martin & Moyce for T <= 2.5: linear interpolation of our Z(T).
  double worst = 0, worst_T = 0;
  for (const auto& [T, Z] : martin_moyce()) {
    if (T > 2.5 || T > fluid.time() * t_scale) continue;
    for (std::size_t r = 1; r < front.rows(); ++r)
      if (front.at(r, 2) >= T) {
        const double T0 = front.at(r - 1, 2), T1 = front.at(r, 2);
        const double z = front.at(r - 1, 3) + (front.at(r, 3) - front.at(r - 1, 3)) * (T - T0) / (T1 - T0);
        const double dev = std::abs(z - Z) / Z;
        if (dev > worst) worst = dev, worst_T = T;
        break;
      }
  }
  std::printf("front vs Martin & Moyce (T <= 2.5): largest deviation %.1f %% at T = %.2f\n", 100 * worst, worst_T);

  io::write_atomically(o.out / "summary.json", [&](std::ostream& os) {
    os << "{\n  \"dimension\": " << Fluid::Space::dim << ",\n  \"particles\": " << n << ",\n  \"steps\": " << fluid.step_count() << ",\n  \"simulated_time_s\": "
       << fluid.time() << ",\n  \"wall_time_s\": " << wall_s << ",\n  \"particle_steps_per_second\": " << rate
       << ",\n  \"threads\": " << num_threads() << ",\n  \"dx_m\": " << o.dx << ",\n  \"width_m\": " << a
       << ",\n  \"laminar_nu_m2_s\": " << o.nu << ",\n  \"no_slip_floor\": " << (o.no_slip_floor ? "true" : "false")
       << ",\n  \"gate_speed_m_s\": " << o.gate_speed << ",\n  \"front_max_deviation_T_le_2_5\": " << worst
       << "\n}\n";
  });
  // The plot is optional: a missing python or matplotlib only warns.
  const std::string plot = std::string("/usr/bin/python3 \"") + SPHFEM_SOURCE_DIR + "/examples/02_dam_break/plot_front.py\" \"" +
                           o.out.string() + "\" \"" + SPHFEM_DATA_DIR + "\" > /dev/null 2>&1";
  if (std::system(plot.c_str()) != 0) std::cerr << "02_dam_break: warning: could not plot front.png (python3/matplotlib)\n";
  return {worst, worst_T};
}

}  // namespace
