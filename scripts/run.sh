#!/bin/sh
# The main command: install what is missing, build, and run the flagship
# scenario (the paper's Table 1), writing its table and plot into ./out.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${AVA_BUILD_DIR:-$here/build}
sh "$here/scripts/build.sh"
cd "$here"
exec "$build/bin/avashear" scenarios/vdls_table1.lua "$@"
