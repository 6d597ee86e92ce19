#!/bin/sh
# Install, from Debian 12 packages, what avashear needs to build, test and plot
# (and with --dev, the sanitizer, valgrind and fuzzing tools).
# Idempotent: packages already present are left alone, and apt is only called
# when something is missing.  Run as root, or with sudo available.
set -eu

# build: compiler, CMake, pkg-config; engine: GSL; binding and host: Lua 5.4
# and readline; plots at run time: gnuplot (no X11); tests: the stock lua5.4
# and python3 (standard library only) to drive the host program.
PACKAGES="build-essential cmake pkg-config libgsl-dev liblua5.4-dev lua5.4 \
libreadline-dev gnuplot-nox python3"

# --dev, for the reliability tools (scripts/sanitize.sh, valgrind.sh,
# fuzz.sh): clang with its sanitizer runtimes and libFuzzer, and valgrind.
# gcc's own sanitizer runtimes come with build-essential.
DEV_PACKAGES="clang libclang-rt-14-dev valgrind"
for arg in "$@"; do
    case "$arg" in
        --dev) PACKAGES="$PACKAGES $DEV_PACKAGES" ;;
        *) echo "usage: $0 [--dev]" >&2; exit 2 ;;
    esac
done

missing=""
for p in $PACKAGES; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
        missing="$missing $p"
    fi
done

if [ -z "$missing" ]; then
    echo "setup: all packages present"
    exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null 2>&1 || { echo "setup: need root or sudo to install:$missing" >&2; exit 1; }
    SUDO=sudo
fi
echo "setup: installing$missing"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $missing
