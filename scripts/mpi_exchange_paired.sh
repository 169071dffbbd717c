#!/usr/bin/env bash
# Paired timing of the MPI exchange: two builds of examples/08_mpi_dam_break (OLD, NEW)
# alternating, on 2 ranks x 1 thread, the 3-D column (125 000 particles, 100 steps) in
# slabs and cut by bisection and the 2-D one (20 000 particles, 2 000 steps) in slabs,
# `REPS` rounds (default 3). One CSV row per run in OUT/exchange.csv (the example's
# scaling.csv row, with the round and the build in front).
# usage: scripts/mpi_exchange_paired.sh OLD_BINARY NEW_BINARY OUT_DIR
set -euo pipefail
old=${1:?usage: scripts/mpi_exchange_paired.sh OLD_BINARY NEW_BINARY OUT_DIR}
new=${2:?usage: scripts/mpi_exchange_paired.sh OLD_BINARY NEW_BINARY OUT_DIR}
out=${3:?usage: scripts/mpi_exchange_paired.sh OLD_BINARY NEW_BINARY OUT_DIR}
source "$(dirname "$0")/mpi_run_row.sh"
mkdir -p "$out/runs"
all="$out/exchange.csv"; rm -f "$all"
for rep in $(seq 1 "${REPS:-3}"); do
  for cfg in "3 100 slabs" "3 100 bisection" "2 2000 slabs"; do
    set -- $cfg
    for build in old new; do
      bin=$old; [ "$build" = new ] && bin=$new
      run_row "$all" "rep,build," "$rep,$build," "$out/runs/${1}d_$3_${build}_rep$rep" 2 "$bin" \
        --dim "$1" --steps "$2" --threads 1 --cuts "$3"
    done
  done
done
echo "mpi_exchange_paired.sh: $(($(wc -l < "$all") - 1)) rows in $all"
