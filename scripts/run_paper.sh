#!/usr/bin/env bash
# Runs the paper's six scenes (examples/scenes/plate_{05,10,15}mm_{damped,undamped}.json)
# with sphfem-run, then writes the comparison (scripts/compare_paper.py).
#
# usage: scripts/run_paper.sh [--bin PATH] [--out DIR] [--threads N] [--quick] [--end-time T] [--jobs J]
#   --bin      the sphfem-run program (default: build/examples/sphfem-run)
#   --out      output root (default: out/paper); run k goes to DIR/<scene>, the
#              comparison to DIR/comparison/comparison.md (+ PNGs)
#   --threads  passed on to sphfem-run
#   --quick    passed on: coarse, short runs (a smoke test of the whole chain)
#   --end-time passed on: simulated time, s (with --quick: the coarse scene run this long)
#   --jobs     runs at most J scenes at the same time (default 1; each gets --threads)
# Each run's output (progress lines) goes to DIR/<scene>.log.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin="$root/build/examples/sphfem-run"
out="$root/out/paper"
extra=()
jobs=1
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --threads) extra+=(--threads "$2"); shift 2 ;;
    --quick) extra+=(--quick); shift ;;
    --end-time) extra+=(--end-time "$2"); shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    *) echo "run_paper.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -x "$bin" ] || { echo "run_paper.sh: no sphfem-run at $bin (build it, or pass --bin)" >&2; exit 2; }
mkdir -p "$out"
runs=()
pids=()
status=0
run_one() {
  local scene=$1
  local start
  start=$(date +%s)
  if "$bin" "$root/examples/scenes/$scene.json" --out "$out/$scene" ${extra[@]+"${extra[@]}"} >"$out/$scene.log" 2>&1; then
    echo "== $scene took $(( $(date +%s) - start )) s"
  else
    echo "== $scene FAILED after $(( $(date +%s) - start )) s (see $out/$scene.log)"
    return 1
  fi
}
for plate in 05 10 15; do
  for damping in damped undamped; do
    scene="plate_${plate}mm_${damping}"
    echo "== $scene"
    run_one "$scene" &
    pids+=($!)
    runs+=("$out/$scene")
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do sleep 1; done
  done
done
for p in "${pids[@]}"; do wait "$p" || status=1; done
[ "$status" -eq 0 ] || { echo "run_paper.sh: a run failed" >&2; exit 1; }
/usr/bin/python3 "$root/scripts/compare_paper.py" --out "$out/comparison" "${runs[@]}"
echo "comparison: $out/comparison/comparison.md"
