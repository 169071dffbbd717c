// Memory per particle and wall time against N: the dam break (paper policies,
// h = 1.33 dx unless --h-factor, fixed dt = 2e-5 s) at N from 10^4 to 10^6
// particles, in 2-D (column 1 x 2 m in a 4 x 3 m tank) or with --dim 3 in 3-D
// (DualSPHysics' 3-D dam break without its obstacle: water 0.4 x 0.67 x 0.3 m in a
// 1.6 x 0.67 x 0.4 m tank, free-slip walls). Each N runs in its own child process, so the peak resident set
// (VmHWM of /proc/self/status) belongs to that N alone. Prints one CSV row per N
// and, with --json FILE, writes the rows and the log-log slope of time per step
// against N (1 = linear).
//
//   bench_memory_scaling [--threads T] [--json FILE] [--sizes N1,N2,...] [--work PS]
//                        [--scalar float|double] [--dim 2|3] [--h-factor K]
// `--sizes 20000 --threads 2 --scalar float` is the peer comparison's case.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <sphfem/io/atomic_file.hpp>
#include <sphfem/sph.hpp>

using namespace sphfem;

namespace {

/// Peak resident set size of this process, bytes (VmHWM), or -1.
double peak_rss_bytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return 1024.0 * std::stod(line.substr(6));
  return -1;
}
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Row {
  long n = 0, steps = 0;
  double wall_per_step = 0, cpu_per_step = 0, rss = 0, rss_before = 0, ghosts = 0;
};

/// One N, scalars and dimension of `S`: in 2-D the column 1 × 2 m (dx = √(2/N)) in
/// the 4 × 3 m tank; in 3-D the block 0.4 × 0.67 × 0.3 m (dx = ∛(V/N)) in the
/// 1.6 × 0.67 × 0.4 m tank, gravity along z. h = `h_factor` dx.
template <class S>
Row run_case(long target, double work, int threads, double h_factor) {
  using V = typename S::Vector;
  using T = typename S::Scalar;
  constexpr bool three = S::dim == 3;
  set_num_threads(threads);
  Row row;
  row.rss_before = peak_rss_bytes();
  const double g = 9.81, depth = three ? 0.3 : 2.0;
  const double dx = three ? std::cbrt(0.4 * 0.67 * 0.3 / static_cast<double>(target))
                          : std::sqrt(2.0 / static_cast<double>(target));
  const auto at = [](double x, double y, double z) {
    if constexpr (three) return V(T(x), T(y), T(z));
    else return V(T(x), T(z));
  };
  const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(g, depth), .gamma = 7};
  sph::FluidParams<S> params{.h = T(h_factor * dx), .dx = T(dx), .gravity = at(0, 0, -g),
                             .tank = {.box = three ? Box<S>{at(0, 0, 0), at(1.6, 0.67, 0.4)} : Box<S>{at(0, 0, 0), at(4, 0, 3)}}};
  const Box<S> water = three ? Box<S>{at(0, 0, 0), at(0.4, 0.67, 0.3)} : Box<S>{at(0, 0, 0), at(1, 0, 2)};
  sph::Fluid<S> fluid(sph::water_block(water, T(dx), eos, g), params, eos, sph::Monaghan{.alpha = 1, .beta = 0.2},
                      sph::XSPH{.eps = 0.05});
  row.n = static_cast<long>(fluid.particles().size());
  for (int i = 0; i < 2; ++i) fluid.step(T(2e-5));  // first touch of every buffer
  row.steps = std::max(5L, static_cast<long>(work / static_cast<double>(row.n)));
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpu_seconds();
  for (long i = 0; i < row.steps; ++i) fluid.step(T(2e-5));
  row.cpu_per_step = (cpu_seconds() - c0) / static_cast<double>(row.steps);
  row.wall_per_step =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / static_cast<double>(row.steps);
  row.ghosts = static_cast<double>(fluid.ghost_count());
  row.rss = peak_rss_bytes();
  return row;
}

/// Least-squares slope of log y against log x.
double loglog_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double k = static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
  }
  return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

}  // namespace

int main(int argc, char** argv) try {
  int threads = 1;
  bool single = false;  // float scalars instead of double
  int dim = 2;
  double h_factor = 1.33;
  std::string json;
  std::vector<long> sizes{10000, 31623, 100000, 316228, 1000000};
  double work = 4e6;  // particle-steps timed per N
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument("bench_memory_scaling: " + a + " needs a value");
      return argv[++i];
    };
    if (a == "--threads") threads = std::stoi(next());
    else if (a == "--json") json = next();
    else if (a == "--work") work = std::stod(next());
    else if (a == "--dim") {
      const std::string v = next();
      if (v != "2" && v != "3") invalid("bench_memory_scaling", "--dim", "be 2 or 3", v);
      dim = std::stoi(v);
    } else if (a == "--h-factor") {
      h_factor = std::stod(next());
      if (!(h_factor >= 1 && h_factor <= 2.5)) invalid("bench_memory_scaling", "--h-factor", "be in [1, 2.5]", h_factor);
    }
    else if (a == "--scalar") {
      const std::string v = next();
      if (v != "float" && v != "double") invalid("bench_memory_scaling", "--scalar", "be float or double", v);
      single = v == "float";
    }
    else if (a == "--sizes") {
      sizes.clear();
      std::stringstream ss(next());
      for (std::string t; std::getline(ss, t, ',');) sizes.push_back(std::stol(t));
    } else if (a.rfind("--benchmark", 0) == 0) continue;  // tolerated so a bench_* loop may pass them
    else throw std::invalid_argument("bench_memory_scaling: unknown option " + a);
  }
  std::vector<Row> rows;
  std::printf("N,steps,wall_s_per_step,cpu_s_per_step,particle_steps_per_s,peak_rss_MB,bytes_per_particle,"
              "bytes_per_particle_above_start,ghosts\n");
  for (long n : sizes) {
    int fd[2];
    if (pipe(fd) != 0) throw std::runtime_error("bench_memory_scaling: pipe failed");
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("bench_memory_scaling: fork failed");
    if (pid == 0) {
      close(fd[0]);
      Row r{};
      try {
        if (dim == 3) r = single ? run_case<Space3f>(n, work, threads, h_factor) : run_case<Space3d>(n, work, threads, h_factor);
        else r = single ? run_case<Space2f>(n, work, threads, h_factor) : run_case<Space2d>(n, work, threads, h_factor);
      } catch (const std::exception& e) {
        std::cerr << e.what() << '\n';
        _exit(1);
      }
      if (write(fd[1], &r, sizeof r) != static_cast<ssize_t>(sizeof r)) _exit(1);
      _exit(0);
    }
    close(fd[1]);
    Row r{};
    const bool got = read(fd[0], &r, sizeof r) == static_cast<ssize_t>(sizeof r);
    close(fd[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    if (!got || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
      throw std::runtime_error("bench_memory_scaling: the case N = " + std::to_string(n) + " failed");
    rows.push_back(r);
    std::printf("%ld,%ld,%.6g,%.6g,%.4g,%.1f,%.0f,%.0f,%.0f\n", r.n, r.steps, r.wall_per_step, r.cpu_per_step,
                static_cast<double>(r.n) / r.wall_per_step, r.rss / 1e6, r.rss / static_cast<double>(r.n),
                (r.rss - r.rss_before) / static_cast<double>(r.n), r.ghosts);
    std::fflush(stdout);
  }
  std::vector<double> xn, yw, yc;
  for (const Row& r : rows) xn.push_back(static_cast<double>(r.n)), yw.push_back(r.wall_per_step), yc.push_back(r.cpu_per_step);
  const double sw = rows.size() > 1 ? loglog_slope(xn, yw) : 0, sc = rows.size() > 1 ? loglog_slope(xn, yc) : 0;
  std::printf("log-log slope of time per step against N: wall %.3f, cpu %.3f (1 = linear); %d-D, h = %.3g dx, %d thread(s), %s\n",
              sw, sc, dim, h_factor, threads, single ? "float" : "double");
  if (!json.empty()) {
    io::write_atomically(json, [&](std::ostream& os) {
      os << "{\n  \"scalar\": \"" << (single ? "float" : "double") << "\",\n  \"dim\": " << dim << ",\n  \"h_factor\": " << h_factor
         << ",\n  \"threads\": " << threads << ",\n  \"slope_wall\": " << sw << ",\n  \"slope_cpu\": " << sc
         << ",\n  \"rows\": [\n";
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const Row& r = rows[i];
        os << "    {\"N\": " << r.n << ", \"steps\": " << r.steps << ", \"wall_s_per_step\": " << r.wall_per_step
           << ", \"cpu_s_per_step\": " << r.cpu_per_step << ", \"peak_rss_bytes\": " << r.rss
           << ", \"peak_rss_bytes_at_start\": " << r.rss_before << ", \"ghosts\": " << r.ghosts << "}"
           << (i + 1 < rows.size() ? ",\n" : "\n");
      }
      os << "  ]\n}\n";
    });
  }
  return 0;
} catch (const std::exception& e) {
  std::cerr << e.what() << '\n';
  return 1;
}
