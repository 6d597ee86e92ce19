#!/bin/sh
# Build the libFuzzer harnesses (clang, -DAVA_FUZZ=ON, in ./build-fuzz or
# $AVA_FUZZ_BUILD_DIR) and run each for a bounded time.
#
#   sh scripts/fuzz.sh               # every harness, 60 s each
#   sh scripts/fuzz.sh 600           # 600 s each
#   sh scripts/fuzz.sh 60 engine     # only tests/fuzz/fuzz_engine.c
#
# Each harness starts from its seed corpus tests/fuzz/corpus/<name> (read
# only) and grows a working corpus in <build>/corpus/<name>, kept between
# runs.  A crash, sanitizer report, leak or timeout stops the harness; the
# input is saved in <build>/artifacts/<name>/ and the script fails, printing
# how to replay it.  Prints executions, speed, coverage and crashes per
# harness.  A harness's dictionary, tests/fuzz/<name>.dict (or lua.dict for
# the lua_* harnesses), is passed as -dict.  AVA_FUZZ_JOBS=N runs N workers
# per harness (libFuzzer -fork); AVA_FUZZ_KNOWN is passed to the harnesses
# (see tests/fuzz/README.md).
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${AVA_FUZZ_BUILD_DIR:-$here/build-fuzz}
seconds=${1:-60}
[ $# -gt 0 ] && shift
sh "$here/scripts/setup-debian.sh" --dev

if [ $# -eq 0 ]; then
    for f in "$here"/tests/fuzz/fuzz_*.c; do
        name=$(basename "$f" .c)
        set -- "$@" "${name#fuzz_}"
    done
fi

CC=${FUZZ_CC:-clang} cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAVA_FUZZ=ON \
    -DAVA_VALGRIND_TESTS=OFF >/dev/null
if [ ! -f "$build/tests/fuzz/CTestTestfile.cmake" ]; then
    echo "fuzz: tests/fuzz is not part of the build: tests/CMakeLists.txt needs add_subdirectory(fuzz)" >&2
    exit 1
fi
harnesses="$*"
targets=""
for name in $harnesses; do targets="$targets fuzz_$name"; done
# shellcheck disable=SC2086
cmake --build "$build" --parallel "$(nproc 2>/dev/null || echo 2)" --target $targets

status=0
summary=""
for name in $harnesses; do
    bin="$build/tests/fuzz/fuzz_$name"
    seeds="$here/tests/fuzz/corpus/$name"
    work="$build/corpus/$name"
    art="$build/artifacts/$name"
    log="$build/fuzz_$name.log"
    mkdir -p "$work" "$art"
    rm -f "$art"/*
    set -- -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2048 -max_len=4096 \
        -print_final_stats=1 -artifact_prefix="$art/"
    if [ "${AVA_FUZZ_JOBS:-1}" -gt 1 ]; then
        set -- "$@" -fork="$AVA_FUZZ_JOBS"
    fi
    dict="$here/tests/fuzz/$name.dict"
    case "$name" in lua_*) [ -f "$dict" ] || dict="$here/tests/fuzz/lua.dict" ;; esac
    if [ -f "$dict" ]; then
        set -- "$@" -dict="$dict"
    fi
    [ -d "$here/tests/fuzz/regressions/$name" ] && set -- "$@" "$work" "$seeds" "$here/tests/fuzz/regressions/$name" \
        || set -- "$@" "$work" "$seeds"
    echo "fuzz: $name for $seconds s (log $log)"
    rc=0
    t0=$(date +%s)
    "$bin" "$@" > "$log" 2>&1 || rc=$?
    took=$(( $(date +%s) - t0 ))
    if [ "${AVA_FUZZ_JOBS:-1}" -gt 1 ]; then   # -fork: the last status line of the parent
        last=$(grep -E '^#[0-9]+: ' "$log" | tail -n 1)
        execs=$(echo "$last" | sed -n 's/^#\([0-9]*\):.*/\1/p')
        speed=$(echo "$last" | sed -n 's/.*exec\/s:* *\([0-9]*\).*/\1/p')
    else
        execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
        speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
    fi
    cov=$(grep -E '^#[0-9]+' "$log" | tail -n 1 | sed -n 's/.*cov: *\([0-9]*\).*/\1/p')
    crashes=$(find "$art" -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l | tr -d ' ')
    slow=$(find "$art" -type f -name 'slow-unit-*' | wc -l | tr -d ' ')
    grep -h 'skipped as known findings' "$log" || true
    line="fuzz: $name: ${execs:-?} executions in $took s (${speed:-?} exec/s), coverage ${cov:-?}, $crashes crashes, $slow slow inputs (> 10 s, kept in $art)"
    summary="$summary$line
"
    if [ "$rc" -ne 0 ] || [ "$crashes" -ne 0 ]; then
        status=1
        echo "fuzz: $name FAILED (exit status $rc); the report:"
        grep -E -A 40 'ERROR: |invariant violated|runtime error|Test unit written' "$log" | head -n 80 || tail -n 60 "$log"
        for f in $(find "$art" -type f ! -name 'slow-unit-*'); do
            echo "fuzz: replay with: $bin $f   (or $build/tests/fuzz/fuzz_${name}_replay $f)"
        done
    fi
done
printf '%s' "$summary"
exit $status
