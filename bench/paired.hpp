#pragma once
// Paired comparison of two steppers that live side by side (bench_zero_overhead,
// bench_coupled_step): they take turns in bursts of steps, and each round gives
// one ratio of the two bursts' times, a few tens of milliseconds apart, so the
// host's slow drift (±20 % over minutes on the 2-core VM) cancels in each ratio;
// interleaved Google Benchmark repetitions seconds apart do not achieve that.
// The median and quartiles of the ratios are what docs/performance.md quotes.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>
#include <string_view>
#include <vector>

namespace sphfem_bench {

/// Process CPU time, ms (every thread counts, spinning included).
inline double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}
/// Wall-clock time, ms (what throughput means on several threads).
inline double wall_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

/// Median and quartiles of the per-round ratios a/b, and the medians of a and b (ms per step).
struct PairedResult {
  double a_ms = 0, b_ms = 0, ratio = 0, q1 = 0, q3 = 0;
  double total_ratio = 0;  ///< Σa / Σb over the rounds (what a profile's sample counts compare)
};

// One call boundary per side, so that a profile with call graphs tells the two
// sides apart even where a side's step is inlined into its lambda.
template <class A>
[[gnu::noinline]] void side_a(A& step) { step(); }
template <class B>
[[gnu::noinline]] void side_b(B& step) { step(); }

/// `step_a()` / `step_b()` advance the two sides by one step; one warm-up burst,
/// then `rounds` rounds of `burst` steps each, alternating which side goes first so
/// neither always runs on a warmed-up or a cooled-down machine. `clock()` returns ms.
template <class A, class B, class Clock>
PairedResult paired_ratio(int rounds, int burst, A&& step_a, B&& step_b, Clock&& clock) {
  for (int i = 0; i < burst; ++i) side_a(step_a), side_b(step_b);
  std::vector<double> ta, tb, ratio;
  for (int r = 0; r < rounds; ++r) {
    double a = 0, b = 0;
    for (int side = 0; side < 2; ++side) {
      const bool run_a = (side == 0) == (r % 2 == 0);
      const double t0 = clock();
      if (run_a)
        for (int i = 0; i < burst; ++i) side_a(step_a);
      else
        for (int i = 0; i < burst; ++i) side_b(step_b);
      (run_a ? a : b) = (clock() - t0) / burst;
    }
    ta.push_back(a), tb.push_back(b), ratio.push_back(a / b);
  }
  std::vector<double> sorted = ratio;
  std::sort(sorted.begin(), sorted.end());
  double sa = 0, sb = 0;
  for (std::size_t r = 0; r < ta.size(); ++r) sa += ta[r], sb += tb[r];
  return {median(ta), median(tb), median(ratio), sorted[sorted.size() / 4], sorted[(3 * sorted.size()) / 4], sa / sb};
}

/// Reads `--paired R` and `--paired-filter=S` from the front of argv (removing
/// them, so Google Benchmark sees the rest). Returns R (0: no paired run), or -1
/// after printing the error for a bad R.
inline int take_paired_flags(int& argc, char** argv, std::string& filter, const char* program) {
  if (!(argc > 2 && std::string_view(argv[1]) == "--paired")) return 0;
  const int rounds = std::atoi(argv[2]);
  if (rounds < 1) {
    std::fprintf(stderr, "%s: --paired needs a number of rounds >= 1 (got %s)\n", program, argv[2]);
    return -1;
  }
  for (int i = 3; i < argc; ++i) argv[i - 2] = argv[i];
  argc -= 2;
  constexpr std::string_view flag = "--paired-filter=";
  if (argc > 1 && std::string_view(argv[1]).starts_with(flag)) {
    filter = std::string(argv[1] + flag.size());
    for (int i = 2; i < argc; ++i) argv[i - 1] = argv[i];
    argc -= 1;
  }
  return rounds;
}

}  // namespace sphfem_bench
