#!/bin/sh
# tools/valgrind.sh -- the test suite under valgrind memcheck (driven by `make valgrind`).
#
#   sh tools/valgrind.sh BUILD TEST...
#
# Runs BUILD/tests/<test> for each TEST with Criterion's two workers (--jobs 2, one valgrind each), valgrind
# following Criterion's forked workers (--trace-children=yes) but not the saw-gen / saw-sim
# programs some tests run (they are exercised, unchanged, by `make asan`). Any invalid
# read/write, use of uninitialised memory or definite/indirect leak fails the test
# (--error-exitcode); only libgomp/HDF5/OpenBLAS/Criterion-internal reports are
# suppressed (tests/valgrind.supp, each entry explained). Prints the time per test.
set -u
[ $# -ge 2 ] || { echo "usage: valgrind.sh BUILD TEST..." >&2; exit 2; }
B=$1
shift
command -v valgrind >/dev/null || { echo "valgrind.sh: valgrind not installed" >&2; exit 2; }
export SAW_BIN="$B" SAW_DEFAULT_TABLE="$PWD/tables/default.h5" SAW_UNDER_VALGRIND=1 OMP_NUM_THREADS=2 \
    OPENBLAS_NUM_THREADS=1
# Criterion's own timeouts are wall-clock: give valgrind's ~30x slowdown room.
VG="valgrind --tool=memcheck --trace-children=yes --trace-children-skip=*/saw-gen,*/saw-sim,*/sh,*/h5dump,*/python3* \
  --child-silent-after-fork=yes --leak-check=full --show-leak-kinds=definite,indirect \
  --errors-for-leak-kinds=definite,indirect --error-exitcode=99 --track-origins=no \
  --suppressions=$PWD/tests/valgrind.supp --gen-suppressions=all --num-callers=30"
mkdir -p "$B/valgrind"
fail=0
total0=$(date +%s)
for t in "$@"; do
    log=$B/valgrind/$t.log
    t0=$(date +%s)
    $VG --log-file="$log.%p" "$B/tests/$t" --jobs 2 >"$log.out" 2>&1
    rc=$?
    t1=$(date +%s)
    errs=$(cat "$log".[0-9]* 2>/dev/null | grep -E "ERROR SUMMARY: [1-9]|definitely lost: [1-9]|indirectly lost: [1-9]" | head -3)
    if [ $rc -ne 0 ] || [ -n "$errs" ]; then
        fail=1
        echo "valgrind $t: FAIL (exit $rc, $((t1 - t0)) s); logs $log.*"
        [ -n "$errs" ] && echo "$errs"
        tail -3 "$log.out"
    else
        echo "valgrind $t: clean ($((t1 - t0)) s)"
    fi
done
echo "valgrind: $(( $(date +%s) - total0 )) s in all"
exit $fail
