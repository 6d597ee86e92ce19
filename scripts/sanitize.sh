#!/bin/sh
# Build avashear with AddressSanitizer and UndefinedBehaviorSanitizer
# (-DAVA_SANITIZE=ON) in ./build-asan (or $AVA_ASAN_BUILD_DIR) and run the
# whole ctest suite there; extra arguments go to ctest.
#
#   sh scripts/sanitize.sh             # gcc
#   CC=clang sh scripts/sanitize.sh    # or clang (-shared-libsan)
#
# Any sanitizer report fails the test it happens in: UBSan does not
# recover (-fno-sanitize-recover=all) and LeakSanitizer is on.  The
# sanitizer runtime is a shared library everywhere, so the stock lua5.4
# that runs the Lua specs and scenario checks (not instrumented) can run
# through a wrapper that preloads it before loading the instrumented
# avashear/core.so; the processes it starts inherit the preload, so leak
# checks are off in that wrapper (the same scenarios run leak-checked
# through the instrumented host program, scenario_host_*).  The valgrind
# tests are left out here (valgrind and ASan do not mix): see
# scripts/valgrind.sh.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${AVA_ASAN_BUILD_DIR:-$here/build-asan}
sh "$here/scripts/setup-debian.sh" --dev

cc=${CC:-gcc}
arch=$(uname -m)
extra_cflags=""
extra_ldflags=""
if "$cc" --version 2>/dev/null | grep -qi clang; then
    runtime=$("$cc" -print-file-name="libclang_rt.asan-$arch.so")   # ASan with UBSan inside
    extra_cflags="-shared-libsan"
    extra_ldflags="-shared-libsan -Wl,-rpath,$(dirname "$runtime")"
else
    runtime="$("$cc" -print-file-name=libasan.so) $("$cc" -print-file-name=libubsan.so)"
fi
for lib in $runtime; do
    [ -f "$lib" ] || { echo "sanitize: sanitizer runtime $lib not found for $cc" >&2; exit 1; }
done
lua=$(command -v lua5.4) || { echo "sanitize: lua5.4 not found" >&2; exit 1; }

# lua5.4 on PATH and in the cache is the wrapper, whatever variable a test
# folder finds it with
bindir="$build/sanitize-bin"
mkdir -p "$bindir"
wrapper="$bindir/lua5.4"
cat > "$wrapper" <<WRAP
#!/bin/sh
# lua5.4 with the sanitizer runtime preloaded (written by scripts/sanitize.sh)
ASAN_OPTIONS="\${ASAN_OPTIONS:+\$ASAN_OPTIONS:}detect_leaks=0" \\
LD_PRELOAD="$runtime\${LD_PRELOAD:+ \$LD_PRELOAD}" exec "$lua" "\$@"
WRAP
chmod +x "$wrapper"
PATH="$bindir:$PATH"
export PATH

echo "sanitize: $cc, ASan + UBSan, in $build"
CC=$cc cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAVA_SANITIZE=ON \
    -DCMAKE_C_FLAGS="-fno-sanitize-recover=all $extra_cflags" \
    -DCMAKE_EXE_LINKER_FLAGS="$extra_ldflags" -DCMAKE_SHARED_LINKER_FLAGS="$extra_ldflags" \
    -DCMAKE_MODULE_LINKER_FLAGS="$extra_ldflags" \
    -DAVA_LUA_INTERPRETER="$wrapper" -DAVA_LUA_EXECUTABLE="$wrapper" -DAVA_LUA5_4="$wrapper" \
    -DAVA_VALGRIND_TESTS=OFF ${AVA_CMAKE_ARGS:-} >/dev/null
cmake --build "$build" --parallel "$(nproc 2>/dev/null || echo 2)"

# halt on the first report, with a stack; leaks are reported at exit
ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:abort_on_error=1:detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1}
UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
export ASAN_OPTIONS UBSAN_OPTIONS
cd "$build"
ctest --output-on-failure --parallel "$(nproc 2>/dev/null || echo 2)" -LE valgrind "$@"
