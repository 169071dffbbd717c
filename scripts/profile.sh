#!/usr/bin/env bash
# Profiles the dam-break example (20 000 particles, fixed dt = 2e-5 s, 1 thread)
# and the coupled step of the paper-size scene (bench_coupled_step, BM_coupled)
# with `perf record -e cpu-clock` (a software clock: works where the hardware
# counters are not exposed, as in a VM), and prints the share of each phase.
#
#   scripts/profile.sh [BUILD_DIR] [OUT_DIR]     (defaults: build-bench, BUILD_DIR/profile)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build-bench}"
out="${2:-$build/profile}"
mkdir -p "$out"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSPHFEM_BUILD_BENCHMARKS=ON > "$out/configure.log"
cmake --build "$build" -j2 --target 02_dam_break bench_coupled_step
breakdown() {
  perf report -i "$1" --stdio --no-children --sort dso,symbol -g none 2>/dev/null | "$root/scripts/perf_breakdown.py"
}
echo "== dam break, 20 000 particles, 500 steps of 2e-5 s, 1 thread"
perf record -q -e cpu-clock -F 999 -o "$out/dam_break.perf" -- \
  "$build/examples/02_dam_break" --dx 0.01 --dt 2e-5 --end-time 0.01 --threads 1 --frames-per-second 0 \
  --out "$out/dam_break" > "$out/dam_break.log"
breakdown "$out/dam_break.perf" | tee "$out/dam_break.md"
echo "== coupled step (bench_coupled_step, BM_coupled), 1 thread"
OMP_NUM_THREADS=1 perf record -q -e cpu-clock -F 999 -o "$out/coupled.perf" -- \
  "$build/bench/bench_coupled_step" --benchmark_filter=BM_coupled > "$out/coupled.log"
breakdown "$out/coupled.perf" | tee "$out/coupled.md"
