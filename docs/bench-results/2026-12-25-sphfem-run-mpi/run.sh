#!/bin/bash
# The paper's scene (plate_10mm_damped.json, 20 000 particles) to t = 0.2 s, one run
# after another in REPS rounds: one process on 1 thread, mpirun -np 2 with 1 thread
# per rank (unbound), one process on 2 threads. From the repository root:
#   REPS=2 run.sh OUT_DIR     (summaries in OUT_DIR/<round>-<case>.summary.json)
set -eu
out=${1:?usage: run.sh OUT_DIR}
mkdir -p "$out"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
S=examples/scenes/plate_10mm_damped.json
common=(--end-time 0.2 --no-plots)
for rep in $(seq "${REPS:-2}"); do
  for cfg in single1 np2 single2; do
    run="$out/run-$rep-$cfg"
    start=$(date +%s.%N)
    case $cfg in
      single1) OMP_NUM_THREADS=1 build/examples/sphfem-run $S "${common[@]}" --threads 1 --out "$run" > "$run.log" 2>&1 ;;
      np2) OMP_NUM_THREADS=1 mpirun -np 2 --bind-to none build/examples/sphfem-run $S "${common[@]}" --threads 1 --out "$run" > "$run.log" 2>&1 ;;
      single2) OMP_NUM_THREADS=2 build/examples/sphfem-run $S "${common[@]}" --threads 2 --out "$run" > "$run.log" 2>&1 ;;
    esac
    echo "$rep $cfg $(echo "$(date +%s.%N) - $start" | bc)" >> "$out/wall_times.txt"
    cp "$run/summary.json" "$out/$rep-$cfg.summary.json"
  done
done
