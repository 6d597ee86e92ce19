#!/bin/sh
# The benchmark command (issue 7): install what is missing, build in Release
# with the benchmark programs, run every benchmark side by side and print
# the table (tests/bench/bench.py; docs/benchmarks.md explains it).
#
#   sh scripts/bench.sh [bench.py options: --sets N --rounds R --markdown FILE ...]
#
# Builds in ./build-bench (or $AVA_BENCH_BUILD_DIR), apart from ./build, so
# that the Release benchmark build and the usual build do not collide.
# Takes a few minutes at the default 10^4 parameter sets; run it on an idle
# machine, the spread column says how steady the timings were.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${AVA_BENCH_BUILD_DIR:-$here/build-bench}

# Build tools and libraries (the project's own list), then NumPy and SciPy
# from Debian for the Python references (no PyPI).
sh "$here/scripts/setup-debian.sh"
missing=""
for p in python3-numpy python3-scipy; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
        missing="$missing $p"
    fi
done
if [ -n "$missing" ]; then
    SUDO=""
    if [ "$(id -u)" -ne 0 ]; then
        command -v sudo >/dev/null 2>&1 || { echo "bench: need root or sudo to install:$missing" >&2; exit 1; }
        SUDO=sudo
    fi
    echo "bench: installing$missing"
    export DEBIAN_FRONTEND=noninteractive
    $SUDO apt-get update -qq
    # shellcheck disable=SC2086
    $SUDO apt-get install -y -qq --no-install-recommends $missing
fi

# With the AVA_BENCH option in the project's CMake files, the project build
# with -DAVA_BENCH=ON; until then, tests/bench/CMakeLists.txt standalone,
# which builds the whole project below it in the same layout.
if grep -qs 'AVA_BENCH' "$here/CMakeLists.txt" "$here/tests/CMakeLists.txt"; then
    src=$here
    extra="-DAVA_BENCH=ON"
else
    src=$here/tests/bench
    extra=""
fi
# A build folder configured from the other source folder is reconfigured.
if [ -f "$build/CMakeCache.txt" ] &&
   ! grep -qx "CMAKE_HOME_DIRECTORY:INTERNAL=$src" "$build/CMakeCache.txt"; then
    rm -rf "$build/CMakeCache.txt" "$build/CMakeFiles"
fi
# shellcheck disable=SC2086
cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=Release $extra >/dev/null
cmake --build "$build" --parallel "$(nproc 2>/dev/null || echo 2)" >/dev/null

exec /usr/bin/python3 "$here/tests/bench/bench.py" --build "$build" "$@"
