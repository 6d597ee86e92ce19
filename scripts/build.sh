#!/bin/sh
# Install what is missing (Debian 12), then configure and build avashear in
# ./build (or $AVA_BUILD_DIR).  Shared by the run and test commands.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${AVA_BUILD_DIR:-$here/build}
sh "$here/scripts/setup-debian.sh"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=${AVA_BUILD_TYPE:-RelWithDebInfo} ${AVA_CMAKE_ARGS:-} >/dev/null
cmake --build "$build" --parallel "$(nproc 2>/dev/null || echo 2)"
