#!/bin/sh
# Run the host program under valgrind memcheck: the REPL fed through a pipe
# (tests/valgrind/repl_session.lua) and every scenario in scenarios/, in
# the normal build without sanitizers (./build, or $AVA_BUILD_DIR, built by
# scripts/build.sh).  Fails on any invalid access, uninitialised value or
# leak; each case's valgrind log is in <build>/valgrind/.
#
#   sh scripts/valgrind.sh            # every case
#   sh scripts/valgrind.sh repl scenario:rheologies
#
# The same cases are ctest tests valgrind.* (label "valgrind") when the
# build finds valgrind.  VALGRIND_EXTRA adds valgrind options, e.g.
# VALGRIND_EXTRA=--track-origins=yes.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${AVA_BUILD_DIR:-$here/build}
sh "$here/scripts/setup-debian.sh" --dev
AVA_CMAKE_ARGS="-DAVA_SANITIZE=OFF ${AVA_CMAKE_ARGS:-}" AVA_BUILD_DIR="$build" \
    sh "$here/scripts/build.sh"

if [ $# -eq 0 ]; then
    set -- repl
    for f in "$here"/scenarios/*.lua; do
        name=$(basename "$f" .lua)
        set -- "$@" "scenario:$name"
    done
fi
work="$build/valgrind"
mkdir -p "$work"
jobs=$(nproc 2>/dev/null || echo 2)
echo "valgrind: $# cases, $jobs at a time, logs in $work"
start=$(date +%s)
# each case prints its own verdict; xargs exits non-zero if any failed
status=0
printf '%s\n' "$@" | xargs -P "$jobs" -I CASE \
    sh "$here/tests/valgrind/memcheck.sh" "$build/bin/avashear" "$here" "$work" CASE || status=1
echo "valgrind: $# cases in $(( $(date +%s) - start )) s: $([ $status -eq 0 ] && echo all clean || echo FAILURES above)"
exit $status
