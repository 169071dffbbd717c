#!/usr/bin/env bash
# Runs the paper's six scenes (examples/scenes/plate_{05,10,15}mm_{damped,undamped}.json)
# with sphfem-run, then writes the comparison (scripts/compare_paper.py).
#
# usage: scripts/run_paper.sh [--bin PATH] [--out DIR] [--threads N] [--quick]
#   --bin      the sphfem-run program (default: build/examples/sphfem-run)
#   --out      output root (default: out/paper); run k goes to DIR/<scene>, the
#              comparison to DIR/comparison/comparison.md (+ PNGs)
#   --threads  passed on to sphfem-run
#   --quick    passed on: coarse, short runs (a smoke test of the whole chain)
# Assumes the command line `sphfem-run SCENE.json --out DIR [--threads N] [--quick]`.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin="$root/build/examples/sphfem-run"
out="$root/out/paper"
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --threads) extra+=(--threads "$2"); shift 2 ;;
    --quick) extra+=(--quick); shift ;;
    *) echo "run_paper.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -x "$bin" ] || { echo "run_paper.sh: no sphfem-run at $bin (build it, or pass --bin)" >&2; exit 2; }
runs=()
for plate in 05 10 15; do
  for damping in damped undamped; do
    scene="plate_${plate}mm_${damping}"
    echo "== $scene"
    start=$(date +%s)
    "$bin" "$root/examples/scenes/$scene.json" --out "$out/$scene" ${extra[@]+"${extra[@]}"}
    echo "== $scene took $(( $(date +%s) - start )) s"
    runs+=("$out/$scene")
  done
done
/usr/bin/python3 "$root/scripts/compare_paper.py" --out "$out/comparison" "${runs[@]}"
echo "comparison: $out/comparison/comparison.md"
