// Memory per particle and wall time against N (issue 5 item 3): the 2-D dam break
// (paper policies, h = 1.33 dx, fixed dt = 2e-5 s) at N from 10^4 to 10^6
// particles. Each N runs in its own child process, so the peak resident set
// (VmHWM of /proc/self/status) belongs to that N alone. Prints one CSV row per N
// and, with --json FILE, writes the rows and the log-log slope of time per step
// against N (1 = linear).
//
//   bench_memory_scaling [--threads T] [--json FILE] [--sizes N1,N2,...] [--work PS]
//                        [--scalar float|double]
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

/// One N: column 1 × 2 m (dx = √(2/N)) in the 4 × 3 m tank, scalars of `S`.
template <class S>
Row run_case(long target, double work, int threads) {
  using V = typename S::Vector;
  using T = typename S::Scalar;
  set_num_threads(threads);
  Row row;
  row.rss_before = peak_rss_bytes();
  const double dx = std::sqrt(2.0 / static_cast<double>(target)), g = 9.81;
  const sph::Tait eos{.rho0 = 1000, .c0 = sph::default_sound_speed(g, 2.0), .gamma = 7};
  sph::FluidParams<S> params{.h = T(1.33 * dx), .dx = T(dx), .gravity = V(0, T(-g)),
                             .tank = {.box = Box<S>{V(0, 0), V(4, 3)}}};
  sph::Fluid<S> fluid(sph::water_block(Box<S>{V(0, 0), V(1, 2)}, T(dx), eos, g), params, eos,
                      sph::Monaghan{.alpha = 1, .beta = 0.2}, sph::XSPH{.eps = 0.05});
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
  bool single = false;  // float scalars (Space<2, float>) instead of double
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
        r = single ? run_case<Space2f>(n, work, threads) : run_case<Space2d>(n, work, threads);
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
  std::printf("log-log slope of time per step against N: wall %.3f, cpu %.3f (1 = linear); %d thread(s), %s\n", sw, sc,
              threads, single ? "float" : "double");
  if (!json.empty()) {
    io::write_atomically(json, [&](std::ostream& os) {
      os << "{\n  \"scalar\": \"" << (single ? "float" : "double") << "\",\n  \"threads\": " << threads << ",\n  \"slope_wall\": " << sw << ",\n  \"slope_cpu\": " << sc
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
