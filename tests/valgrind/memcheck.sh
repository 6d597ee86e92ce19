#!/bin/sh
# memcheck.sh AVASHEAR SOURCE_DIR WORK_DIR CASE
#
# Runs the host program under valgrind memcheck for one case:
#   repl            tests/valgrind/repl_session.lua piped into the REPL
#   scenario:NAME   scenarios/NAME.lua run as a script (out= in WORK_DIR)
# and fails (exit 1) on any invalid access, use of uninitialised values,
# or leak (definite, indirect or possible), with valgrind's report on
# stderr.  The program's own exit status must be 0 as well.
# VALGRIND_EXTRA adds options (e.g. --track-origins=yes).
set -eu
if [ $# -ne 4 ]; then
    echo "usage: $0 AVASHEAR SOURCE_DIR WORK_DIR CASE" >&2
    exit 2
fi
exe=$1 src=$2 work=$3 case=$4
command -v valgrind >/dev/null 2>&1 || { echo "memcheck: valgrind not installed" >&2; exit 2; }
name=$(echo "$case" | tr ':/' '__')
mkdir -p "$work"
log="$work/$name.valgrind.log"
out="$work/$name.out"
rm -f "$log"

# 99: valgrind found errors (leaks count as errors with the options below)
set -- valgrind --tool=memcheck --error-exitcode=99 --leak-check=full \
    --show-leak-kinds=definite,indirect,possible \
    --errors-for-leak-kinds=definite,indirect,possible \
    --num-callers=40 --log-file="$log" ${VALGRIND_EXTRA:-} "$exe"

rc=0
case "$case" in
    repl)
        # HOME in the work folder: the REPL's history file stays there
        HOME="$work" "$@" < "$src/tests/valgrind/repl_session.lua" > "$out" 2>&1 || rc=$?
        ;;
    scenario:*)
        scen=${case#scenario:}
        "$@" "$src/scenarios/$scen.lua" "out=$work/$name" > "$out" 2>&1 || rc=$?
        ;;
    *)
        echo "memcheck: unknown case '$case' (repl or scenario:NAME)" >&2
        exit 2
        ;;
esac

summary=$(grep -E "ERROR SUMMARY|in use at exit|no leaks are possible|definitely lost|indirectly lost|possibly lost" "$log" | sed 's/^==[0-9]*== *//' || true)
if [ "$rc" -ne 0 ]; then
    echo "memcheck $case: FAILED (exit status $rc)"
    [ "$rc" -eq 99 ] && echo "valgrind reported errors:" || echo "program output:"
    [ "$rc" -eq 99 ] && cat "$log" || tail -n 40 "$out"
    exit 1
fi
echo "memcheck $case: clean"
echo "$summary"
