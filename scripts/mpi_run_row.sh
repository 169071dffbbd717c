# Sourced by scripts/mpi_scaling.sh and scripts/mpi_exchange_paired.sh: the launcher
# settings they share, and one run of examples/08_mpi_dam_break whose scaling.csv row
# is appended to a gathered CSV.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# OpenMP's default wait policy: PASSIVE puts the threads to sleep at every barrier,
# which cost the 1-rank x 2-thread runs 1.2-1.4x here.
unset OMP_WAIT_POLICY
# Unbound: Open MPI would otherwise bind a rank, and all its threads, to one core.
mpi_over=""; mpirun --version 2>&1 | grep -q "Open MPI" && mpi_over="--oversubscribe --bind-to none"

# run_row ALL_CSV HEAD_PREFIX ROW_PREFIX RUN_DIR RANKS BINARY ARGS...: runs BINARY on
# RANKS ranks with ARGS --out RUN_DIR (its log in RUN_DIR.log), then appends its
# scaling.csv row to ALL_CSV behind ROW_PREFIX (the header, behind HEAD_PREFIX, first).
run_row() {
  local all=$1 head_prefix=$2 row_prefix=$3 run=$4 np=$5 bin=$6
  shift 6
  # shellcheck disable=SC2086
  mpirun -np "$np" $mpi_over "$bin" "$@" --out "$run" > "$run.log" 2>&1 ||
    { echo "$(basename "$0"): run failed, see $run.log" >&2; exit 1; }
  [ -f "$all" ] || head -1 "$run/scaling.csv" | sed "s/^/$head_prefix/" > "$all"
  tail -1 "$run/scaling.csv" | sed "s/^/$row_prefix/" >> "$all"
}
