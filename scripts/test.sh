#!/bin/sh
# The test command: install what is missing, build, run every test.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${AVA_BUILD_DIR:-$here/build}
sh "$here/scripts/build.sh"
cd "$build"
ctest --output-on-failure --parallel "$(nproc 2>/dev/null || echo 2)" "$@"
