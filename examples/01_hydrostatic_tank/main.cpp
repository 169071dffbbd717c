// Example 01: water at rest in a tank. The simplest complete sphfem program: a water
// block initialised in hydrostatic equilibrium settles, and a floor transducer reads
// rho g H. Run `01_hydrostatic_tank --help` for the options.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include <sphfem/io/atomic_file.hpp>
#include <sphfem/io/csv.hpp>
#include <sphfem/sph.hpp>

#include "../common/cli.hpp"

namespace fs = std::filesystem;
using namespace sphfem;
using S = Space2d;
using V = S::Vector;

int main(int argc, char** argv) try {
  CLI::App app{"Water 0.5 m deep in a 1 m wide tank settles; prints the floor pressure against rho g H and fails\n"
               "unless |p / rho g H - 1| < 2 % and max|v| < 1 % sqrt(gH)."};
  fs::path out = "out/01_hydrostatic_tank";
  bool quick = false;
  double dx = 0.01, end_time = 2.0, dt = 0, fps = 20;
  int threads = 0;
  app.option_defaults()->always_capture_default();
  app.add_flag("--quick", quick, "dx = 0.02 m, at most 1 s, 2 frames/s (unless --frames-per-second)");
  app.add_option("--out", out, "output folder");
  app.add_option("--dx", dx, "particle spacing, m")->check(examples::above(0, 0.25));
  app.add_option("--end-time", end_time, "simulated time, s")->check(examples::above(0, 1e4));
  app.add_option("--dt", dt, "fixed time step, s (0: adaptive, CFL 0.25)")->check(examples::in_range(0, 1));
  app.add_option("--threads", threads, "OpenMP threads (0: OpenMP's default)")->check(CLI::Range(0, 4096));
  app.add_option("--frames-per-second", fps, "ParaView frames (particles.pvd) per simulated second (0: none)")
      ->check(examples::in_range(0, 1e4));
  CLI11_PARSE(app, argc, argv);
  if (quick) dx = 0.02, end_time = std::min(end_time, 1.0);
  if (quick && app.count("--frames-per-second") == 0) fps = 2;
  if (threads > 0) set_num_threads(threads);

  const double g = 9.81, H = 0.5, W = 1.0;
  const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(g, H)};
  sph::FluidParams<S> params{.h = 1.33 * dx, .dx = dx, .gravity = V(0, -g),
                             .tank = {.box = Box<S>{V(0, 0), V(W, 0.8)}}};
  sph::Fluid<S> fluid(sph::water_block(Box<S>{V(0, 0), V(W, H)}, dx, eos, g), params, eos, sph::Monaghan{},
                      sph::XSPH{});
  const Index n = fluid.particles().size();
  std::cout << "01_hydrostatic_tank: " << n << " particles, dx = " << dx << " m, c0 = " << eos.c0 << " m/s, "
            << num_threads() << " thread(s)\n";
  fs::create_directories(out);
  sph::FrameWriter frames(out, "particles", fps);  // ParaView: open particles.pvd
  io::CsvSeries probe({"t_s", "p_floor_Pa", "p_over_rho_g_H", "max_speed_m_s"});
  const auto t0 = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  double next_sample = 0, last_report = 0;
  const double p_ref = 1000 * g * H;
  while (fluid.time() < end_time) {
    if (fluid.time() >= next_sample) {
      const double p = sph::Probes(fluid).pressure_at(V(W / 2, 0));
      probe.add_row({fluid.time(), p, p / p_ref, fluid.max_speed()});
      next_sample += 0.01;
    }
    frames.maybe_write(fluid);
    if (dt > 0) fluid.step(dt);
    else fluid.step_adaptive();
    if (wall() - last_report > 5) {
      last_report = wall();
      std::printf("  step %lld, t = %.3f s, wall %.1f s, %.3g particle-steps/s\n", fluid.step_count(), fluid.time(),
                  last_report, static_cast<double>(n) * static_cast<double>(fluid.step_count()) / last_report);
      std::fflush(stdout);
    }
  }
  frames.maybe_write(fluid);
  const double wall_s = wall();
  const double p_floor = sph::Probes(fluid).pressure_at(V(W / 2, 0));
  const double v_max = fluid.max_speed();
  std::printf("done: %lld steps, t = %.3f s, wall %.2f s, %.3g particle-steps/s\n", fluid.step_count(), fluid.time(),
              wall_s, static_cast<double>(n) * static_cast<double>(fluid.step_count()) / wall_s);
  std::printf("floor pressure %.1f Pa = %.4f rho g H; max |v| = %.3g m/s = %.3f %% of sqrt(gH)\n", p_floor,
              p_floor / p_ref, v_max, 100 * v_max / std::sqrt(g * H));
  probe.write(out / "floor_pressure.csv");
  std::printf("%lld ParaView frames in %s\n", frames.frames(), frames.pvd().string().c_str());
  io::write_atomically(out / "summary.json", [&](std::ostream& os) {
    os << "{\n  \"particles\": " << n << ",\n  \"steps\": " << fluid.step_count() << ",\n  \"wall_time_s\": " << wall_s
       << ",\n  \"threads\": " << num_threads() << ",\n  \"p_floor_over_rho_g_H\": " << p_floor / p_ref
       << ",\n  \"max_speed_over_sqrt_gH\": " << v_max / std::sqrt(g * H) << "\n}\n";
  });
  if (std::abs(p_floor / p_ref - 1) > 0.02 || v_max > 0.01 * std::sqrt(g * H)) {
    std::cerr << "01_hydrostatic_tank: the tank did not settle to rho g H (2 %) at rest (1 % sqrt(gH))\n";
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::cerr << e.what() << '\n';
  return 1;
}
