#!/usr/bin/env bash
# One command: install what is missing, build (Release), check that every header
# compiles on its own, and run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
build=${SPHFEM_BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSPHFEM_BUILD_TESTS=ON -DSPHFEM_BUILD_EXAMPLES=ON
cmake --build "$build" -j "$(nproc)"
cmake --build "$build" -j "$(nproc)" --target all_verify_interface_header_sets
ctest --test-dir "$build" --output-on-failure -j "$(nproc)"
