#!/usr/bin/env bash
# Fuzzes the scene reader of sphfem-run (tests/fuzz/scene_fuzz.cpp) with libFuzzer,
# AddressSanitizer and UndefinedBehaviorSanitizer (Debian's clang), for the minutes
# given (default 30). Seeds: examples/scenes and tests/fuzz/regressions. Limits per
# input: 1 s and 2 GB. A finding is written to build-fuzz/findings/ and the script
# exits non-zero; add it to tests/fuzz/regressions/ once fixed (ctest runs that folder).
#   scripts/fuzz.sh [minutes] [-jobs N]
set -euo pipefail
cd "$(dirname "$0")/.."
minutes=${1:-30}
case "$minutes" in ''|*[!0-9.]*) echo "scripts/fuzz.sh: minutes must be a number (got '$minutes')" >&2; exit 2 ;; esac
bash scripts/setup.sh
extra=()
for p in clang libomp-dev; do dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || extra+=("$p"); done
if [ ${#extra[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${extra[@]}"
fi
build=${SPHFEM_FUZZ_BUILD_DIR:-build-fuzz}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DSPHFEM_BUILD_TESTS=ON -DSPHFEM_BUILD_EXAMPLES=OFF -DSPHFEM_BUILD_BENCHMARKS=OFF -DSPHFEM_BUILD_FUZZERS=ON >/dev/null
cmake --build "$build" --target scene_fuzz
corpus="$build/corpus"
mkdir -p "$corpus" "$build/findings"
cp -n examples/scenes/*.json tests/fuzz/regressions/* "$corpus"/ 2>/dev/null || true
# A smaller quarantine than ASan's 256 MB: its periodic recycling pass otherwise
# takes over a second on a loaded machine and is reported as a timeout of
# whatever input was running (two such reports, each input 10 ms when re-run).
export ASAN_OPTIONS=${ASAN_OPTIONS:-quarantine_size_mb=16}
seconds=$(awk -v m="$minutes" 'BEGIN { printf "%d", m * 60 }')
echo "scripts/fuzz.sh: fuzzing the scene reader for $minutes min ($seconds s), corpus $corpus"
set +e
"$build/tests/scene_fuzz" "$corpus" -max_total_time="$seconds" -timeout=1 -rss_limit_mb=2048 -max_len=65536 \
  -dict=tests/fuzz/scene.dict -artifact_prefix="$build/findings/" -print_final_stats=1 "${@:2}" 2>&1 | tee "$build/fuzz.log" | \
  grep -E "^#[0-9]+ +(INITED|DONE|pulse)|ERROR|SUMMARY|stat::|Done " 
rc=${PIPESTATUS[0]}
set -e
echo "scripts/fuzz.sh: libFuzzer exit $rc; log $build/fuzz.log; findings in $build/findings/ ($(ls "$build/findings" | wc -l) files)"
exit "$rc"
