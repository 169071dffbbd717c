#!/usr/bin/env bash
# Builds tests/package/consumer against sphfem twice: installed into a temporary
# prefix and found with find_package, then pulled in with add_subdirectory.
set -euo pipefail
src=$1; work=$2
rm -rf "$work"; mkdir -p "$work"
cmake -S "$src" -B "$work/lib" -DSPHFEM_BUILD_TESTS=OFF -DSPHFEM_BUILD_EXAMPLES=OFF >/dev/null
cmake --install "$work/lib" --prefix "$work/prefix" >/dev/null
cmake -S "$src/tests/package/consumer" -B "$work/fp" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/fp" >/dev/null
"$work/fp/consumer"
cmake -S "$src/tests/package/consumer" -B "$work/as" -DSPHFEM_CONSUMER_MODE=add_subdirectory -DSPHFEM_SOURCE="$src" >/dev/null
cmake --build "$work/as" >/dev/null
"$work/as/consumer"
echo "consumer builds: find_package and add_subdirectory OK"
