#!/bin/sh
# Install every Debian package saw needs (build, tests, plots, fuzzing). Idempotent:
# packages already present are skipped; apt-get runs only when something is missing.
#
#   sh tools/install-deps.sh              the C build, its tests, the plots, fuzzing
#   sh tools/install-deps.sh --bindings   also the MATLAB/Octave and Python bindings'
#                                         toolchain and tests (Octave with mkoctfile,
#                                         scipy for the benchmark, pytest)
# `make` runs the first form when a C dependency is missing; the bindings are optional
# (their tests are skipped without them, see `make test-bindings`) and .ci/run asks for
# them, so CI always runs their tests.
set -eu
PKGS="build-essential pkg-config libhdf5-dev hdf5-tools liblapacke-dev liblapack-dev \
libopenblas-dev libcriterion-dev libinih-dev nettle-dev librandom123-dev \
python3 python3-h5py python3-matplotlib python3-numpy clang libclang-rt-14-dev valgrind"
case "${1:-}" in
    --bindings) PKGS="$PKGS octave liboctave-dev python3-scipy python3-pytest" ;;
    "") ;;
    *) echo "usage: sh tools/install-deps.sh [--bindings]" >&2; exit 2 ;;
esac
missing=""
for p in $PKGS; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing="$missing $p"
    fi
done
if [ -z "$missing" ]; then
    echo "install-deps: all packages present"
    exit 0
fi
echo "install-deps: installing$missing"
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
