#!/usr/bin/env bash
# Builds every benchmark (Release, -DSPHFEM_BUILD_BENCHMARKS=ON) and runs all of
# them, saving one JSON file per program under the results folder.
#
#   scripts/run_benchmarks.sh [RESULTS_DIR]       (default: $BUILD_DIR/results/<UTC date-time>)
#
# Environment: BUILD_DIR (default build-bench), REPETITIONS (default 9),
# FILTER (a --benchmark_filter regex, default all), JOBS (default 2).
# Google Benchmark programs get --benchmark_repetitions=$REPETITIONS
# --benchmark_report_aggregates_only=true --benchmark_enable_random_interleaving=true
# (repetitions of a benchmark and its baseline alternate, so load from other
# processes hits both alike): compare medians. bench_memory_scaling is not a Google
# Benchmark; it writes its own JSON (peak RSS per particle, time per step vs N).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-$root/build-bench}"
results="${1:-$build/results/$(date -u +%Y%m%dT%H%M%SZ)}"
reps="${REPETITIONS:-9}"
filter="${FILTER:-.}"
mkdir -p "$results"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSPHFEM_BUILD_BENCHMARKS=ON \
      -DSPHFEM_BUILD_TESTS=OFF -DSPHFEM_BUILD_EXAMPLES=OFF > "$results/configure.log"
targets=$(cmake --build "$build" --target help | sed -n 's/^\(bench_[A-Za-z0-9_]*\):.*/\1/p' | sort -u)
[ -n "$targets" ] || { echo "run_benchmarks: no bench_* targets" >&2; exit 1; }
# shellcheck disable=SC2086
cmake --build "$build" -j "${JOBS:-2}" --target $targets
{ echo "commit: $(git -C "$root" rev-parse HEAD 2>/dev/null || echo unknown)"; echo "date: $(date -u)";
  echo "host: $(uname -a)"; nproc; uptime; } > "$results/machine.txt"
status=0
for t in $targets; do
  exe="$build/bench/$t"
  [ -x "$exe" ] || continue
  echo "== $t"
  if [ "$t" = bench_memory_scaling ]; then
    "$exe" --threads 1 --json "$results/$t.json" | tee "$results/$t.txt" || status=1
  else
    "$exe" --benchmark_filter="$filter" --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true \
           --benchmark_enable_random_interleaving=true \
           --benchmark_out="$results/$t.json" --benchmark_out_format=json | tee "$results/$t.txt" || status=1
  fi
done
echo "results in $results"
exit $status
