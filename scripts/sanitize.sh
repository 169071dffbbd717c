#!/usr/bin/env bash
# The test suite under sanitizers (docs/reliability.md).
#   scripts/sanitize.sh            AddressSanitizer + UndefinedBehaviorSanitizer (g++):
#                                  the whole suite (unit tests, the scene-reader corpus, the
#                                  examples' --quick runs and sphfem-run's script tests);
#                                  any report fails
#   scripts/sanitize.sh --unit     the same without the examples (their build is the long part)
#   scripts/sanitize.sh --thread   ThreadSanitizer (clang, libomp): the tests labelled
#                                  with the OpenMP paths (threads, pair sums, fluid, contact)
#   -R REGEX                       only the ctest names matching REGEX
#   --targets "T..."               build only these targets (e.g. test_sph: one program per test module); default all
# Time limits are scaled by 10 (SPHFEM_TEST_TIMEOUT_SCALE); SPHFEM_SANITIZE_BUILD_DIR
# picks the build folder.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=address
regex=""
targets=""
examples=ON
while [ $# -gt 0 ]; do
  case "$1" in
    --thread) mode=thread ;;
    --unit) examples=OFF ;;
    -R) shift; regex=${1:?"-R needs a regular expression"} ;;
    --targets) shift; targets=${1:?"--targets needs a list of targets"} ;;
    -h|--help) sed -n 2,13p "$0"; exit 0 ;;
    *) echo "scripts/sanitize.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
  shift
done
bash scripts/setup.sh
if [ "$mode" = thread ]; then
  examples=OFF
  for p in clang libomp-dev; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || {
      SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
      DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "$p"; }
  done
  build=${SPHFEM_SANITIZE_BUILD_DIR:-build-tsan}
  flags="-fsanitize=thread -g -O1"
  compiler=(-DCMAKE_CXX_COMPILER=clang++)
  [ -n "$regex" ] || regex='^(contact\.threads|sph\.pair_sums|sph\.fluid|sph\.recorded_bits|contact\.seams)$'
  # libomp is not built with TSan: Archer (LLVM's OpenMP tool for TSan) tells TSan
  # about OpenMP's barriers, reductions and task edges, and the runtime's own
  # uninstrumented code is left out of the reports.
  archer=$(ls /usr/lib/llvm-*/lib/libarcher.so 2>/dev/null | head -n 1 || true)
  [ -n "$archer" ] || { echo "scripts/sanitize.sh: libarcher.so (libomp-dev) not found; TSan would report OpenMP's own synchronisation" >&2; exit 2; }
  export OMP_TOOL_LIBRARIES="$archer"
  export ARCHER_OPTIONS="verbose=1"
  export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 ignore_noninstrumented_modules=1"
else
  build=${SPHFEM_SANITIZE_BUILD_DIR:-build-asan}
  flags="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O1"
  compiler=()
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
fi
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${compiler[@]}" \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="${flags%% -g*}" \
  -DSPHFEM_BUILD_TESTS=ON -DSPHFEM_BUILD_EXAMPLES=$examples -DSPHFEM_BUILD_BENCHMARKS=OFF -DSPHFEM_TEST_TIMEOUT_SCALE=10 >/dev/null
if [ -n "$targets" ]; then
  # shellcheck disable=SC2086
  cmake --build "$build" -j "${SPHFEM_JOBS:-$(nproc)}" --target $targets
else
  cmake --build "$build" -j "${SPHFEM_JOBS:-$(nproc)}"
fi
args=(--test-dir "$build" --output-on-failure -j "$(nproc)" -LE "slow|package")
[ -z "$regex" ] || args+=(-R "$regex")
ctest "${args[@]}"
echo "scripts/sanitize.sh: $mode sanitizer: clean"
