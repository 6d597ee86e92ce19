#!/bin/sh
# Where the time goes, in instructions (callgrind: deterministic, unlike
# timings on a shared machine), for the benchmarks that miss a target:
# the C API against the minimal loops, the Lua loop and ava.sweep, the fit.
#
#   sh tests/bench/profile.sh [BUILD]     (default ./build-bench)
#
# Needs valgrind and a benchmark build (scripts/bench.sh makes one) and the
# sets file bench.py wrote into BUILD/bench-work/.  Prints instructions per
# profile (or per fit) by function, inclusive, for the first 2000 sets (the
# programs' 500-set warm-up included, so every count is divided by 2500).
# The callgrind files stay in BUILD/bench-work/profile/ for callgrind_annotate.
set -eu
here=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$here/build-bench}" && pwd)
work=$build/bench-work
command -v valgrind >/dev/null || { echo "profile: valgrind is needed" >&2; exit 1; }
[ -f "$work/sets.csv" ] || { echo "profile: run scripts/bench.sh first ($work/sets.csv)" >&2; exit 1; }
tmp=$work/profile          # the callgrind files stay here for callgrind_annotate
mkdir -p "$tmp"
head -n 2001 "$work/sets.csv" > "$tmp/sets.csv"

cg() {  # name, command...: run under callgrind, keep the output
    name=$1; shift
    valgrind --tool=callgrind --callgrind-out-file="$tmp/$name.cg" "$@" >/dev/null 2>&1
}
show() {  # name, divisor, label, function-name pattern
    echo "== $3 (instructions per $4, inclusive)"
    callgrind_annotate --inclusive=yes "$tmp/$1.cg" 2>/dev/null |
        awk -v d="$2" -v pat="$5" '
            /PROGRAM TOTALS/ { gsub(",", "", $1); printf "%12.0f  total\n", $1 / d; next }
            { line = $0; sub(/ \[[^]]*\]$/, "", line); k = split(line, a, " "); f = a[k]; sub(/.*:/, "", f) }
            f ~ pat { n = $1; gsub(",", "", n);
                       if (!(f in seen)) { seen[f] = 1; printf "%12.0f  %s\n", n / d, f } }' | head -n 40
}

bp=$build/bench/bench_profiles
# PROFILE_REUSE=1: only print the summaries of the files of a previous run.
[ -n "${PROFILE_REUSE:-}" ] || {
cg api "$bp" api sets="$tmp/sets.csv" out="$tmp/u.txt"
cg api6 "$bp" api sets="$tmp/sets.csv" out="$tmp/u.txt" tol=1e-6
for r in trap lobatto2 lobatto; do cg "$r" "$bp" minimal sets="$tmp/sets.csv" out="$tmp/u.txt" rule="$r"; done
for m in solve prebuilt sweep problem base construct; do
    cg "lua_$m" "$build/bin/avashear" "$here/tests/bench/bench_lua.lua" "$m" "$tmp/sets.csv" "$tmp/u.txt"
done
cg fit "$build/bench/bench_fit" min_time=0.000001
}

engine='^(ava_solve_branch|ava__integrate|interval.*|accept|ava__eval_prescribed|ava__invert|norem_shear_rate|norem_split|exponential_value|exp@.*|fmax|ava_norem_production_decay|ava_problem_check)$'
show api 2500 "C API, default tolerance" profile "$engine"
show api6 2500 "C API, tolerance 1e-6" profile "$engine"
for r in trap lobatto2 lobatto; do show "$r" 2500 "minimal loop, $r" profile '^(lim_.*|exp@.*|mode_minimal)$'; done
lua='^(l_solve|l_readopts|l_problem_read|l_problem_new|l_profile_new|l_profile_row|l_solve_rows|l_batch_row|l_plan_start|l_plan_rows|l_plan_new|ava_branch_count|ava_solve_branch|l_slope_new|l_norem_new|l_rke_exponential|l_profile_index|lua_newuserdatauv|luaC_step|malloc|free|cfree.*|realloc|_int_malloc|_int_free|malloc_consolidate|lua_callk|lua_pcallk)$'
for m in solve prebuilt sweep problem base construct; do show "lua_$m" 2500 "Lua, $m (includes reading the sets file)" profile "$lua"; done
echo "== fit: 12 fits (6 rows, each fitted twice)"
show fit 12 "fit" fit '^(ava_fit|model_f|ava_solve_branch|gsl_multifit_nlinear_eval_df|gsl_multifit_nlinear_eval_f|gsl_multifit_nlinear_init|interval.*|ava__eval_prescribed|accept|norem_split)$'
