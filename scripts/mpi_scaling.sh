#!/usr/bin/env bash
# Measures examples/08_mpi_dam_break on this machine and gathers the rows into one
# CSV: 2-D (20 000 particles, 2 000 steps) and 3-D (125 000 particles, 100 steps),
# each as 1 rank x 1 thread, 2 ranks x 1 thread, 1 rank x 2 threads and 4 ranks x 1
# thread (oversubscribed beyond the cores: its halo and bytes are geometry, its times
# are not), the ranks cut into slabs and by bisection, alternating, `REPS` times
# (default 3). Then scripts/project_scaling.py projects the figures to a cluster.
# usage: scripts/mpi_scaling.sh OUT_DIR [BUILD_DIR]
set -euo pipefail
out=${1:?usage: scripts/mpi_scaling.sh OUT_DIR [BUILD_DIR]}
build=${2:-build}
ex="$build/examples/08_mpi_dam_break"
[ -x "$ex" ] || { echo "mpi_scaling.sh: $ex not found (build with MPI first)" >&2; exit 2; }
source "$(dirname "$0")/mpi_run_row.sh"
mkdir -p "$out/runs"
all="$out/scaling.csv"; rm -f "$all"
for rep in $(seq 1 "${REPS:-3}"); do
  for dim in 2 3; do
    steps=2000; [ "$dim" = 3 ] && steps=100
    for cfg in "1 1 slabs" "2 1 slabs" "2 1 bisection" "1 2 slabs" "4 1 slabs" "4 1 bisection"; do
      set -- $cfg
      run_row "$all" "rep," "$rep," "$out/runs/${dim}d_np$1_t$2_$3_rep$rep" "$1" "$ex" \
        --dim "$dim" --steps "$steps" --threads "$2" --cuts "$3"
    done
  done
done
echo "mpi_scaling.sh: $(($(wc -l < "$all") - 1)) rows in $all"
