#!/bin/bash
# sphfem-run in one process, one thread: an older build (OLD_BIN) against this tree's
# build/examples/sphfem-run, alternating, on quick_plate --quick to 0.3 s (3 rounds)
# and the paper's scene to 0.1 s (2 rounds). From the repository root:
#   paired.sh OLD_BIN OUT_DIR      (wall times in OUT_DIR/times.txt)
set -eu
old=${1:?usage: paired.sh OLD_BIN OUT_DIR}
out=${2:?usage: paired.sh OLD_BIN OUT_DIR}
mkdir -p "$out"
run() {  # scene end rounds label
  for rep in $(seq "$3"); do
    for which in old new; do
      bin=$([ $which = old ] && echo "$old" || echo build/examples/sphfem-run)
      dir="$out/$4-$rep-$which"
      OMP_NUM_THREADS=1 "$bin" "examples/scenes/$1.json" $5 --end-time "$2" --threads 1 --no-plots --out "$dir" > "$dir.log" 2>&1
      echo "$1 $rep $which $(/usr/bin/python3 -c "import json, sys; print(json.load(open(sys.argv[1]))['wall_time_s'])" "$dir/summary.json")" >> "$out/times.txt"
    done
  done
}
run quick_plate 0.3 3 q --quick
run plate_10mm_damped 0.1 2 p ""
