#!/usr/bin/env bash
# The main command: installs what is missing (scripts/setup.sh), builds sphfem-run
# (Release, only that program), and runs the paper's 10 mm damped rubber plate at
# the paper's resolution (20 000 particles, 120 elements, dt = 2e-5 s, 1 s).
#
# usage: bash scripts/quickstart.sh [--quick] [--threads N] [--end-time T]
#   the options are passed on to sphfem-run (--quick: coarse and short, ~1 minute)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/setup.sh
build="$root/build"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --target sphfem-run -j"$(nproc)"
out="$root/out/plate_10mm_damped"
start=$(date +%s)
"$build/examples/sphfem-run" examples/scenes/plate_10mm_damped.json --out "$out" "$@"
echo "quickstart: the run took $(( $(date +%s) - start )) s"
echo "quickstart: results in $out:"
echo "  summary.json (peak tip displacement, peak wall pressure and its height, energy transferred, timings)"
echo "  tip.csv pressure.csv energy.csv front.csv gauges.csv contact.csv  (+ tip.png pressure.png energy.png)"
echo "  fluid.pvd structure.pvd  (open in ParaView)"
