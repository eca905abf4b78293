#!/bin/sh
# tools/fuzz.sh -- run every libFuzzer target for a fixed time (driven by `make fuzz`).
#
#   sh tools/fuzz.sh FUZZ_BUILD SECONDS SAW_GEN TARGET...
#
# Each target FUZZ_BUILD/fuzz_<t> runs SECONDS on two corpus folders: FUZZ_BUILD/corpus/<t>
# (the working corpus libFuzzer adds new inputs to; kept between runs) and the committed
# seeds tests/fuzz/corpus/<t> (read only). The table target also gets a freshly generated
# tiny table (tests/fuzz/tiny.ini through SAW_GEN sweep) so its seed always has the current
# schema. A finding (crash, hang > 10 s, leak, ASan/UBSan report, > 2 GB) stops that target;
# the input is saved as FUZZ_BUILD/findings/<t>/crash-... and the script exits 1 after
# running the others. Prints executions per target.
set -u
[ $# -ge 4 ] || { echo "usage: fuzz.sh FUZZ_BUILD SECONDS SAW_GEN TARGET..." >&2; exit 2; }
B=$1 SECS=$2 GEN=$3
shift 3
case $SECS in ''|*[!0-9]*) echo "fuzz.sh: SECONDS must be a whole number, got '$SECS'" >&2; exit 2;; esac

# HDF5: no file locking on the memfd inputs; UBSan: abort with a stack trace.
export HDF5_USE_FILE_LOCKING=FALSE
export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:allocator_may_return_null=1}"
# libhdf5's own leaks on corrupt files: see tests/fuzz/lsan.supp.
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1

mkdir -p "$B/seed/table"
if [ -x "$GEN" ]; then
    "$GEN" sweep --config tests/fuzz/tiny.ini -o "$B/seed/table/tiny.h5" --quiet >/dev/null \
        || { echo "fuzz.sh: cannot generate the seed table with $GEN" >&2; exit 1; }
fi

fail=0
summary=""
for t in "$@"; do
    bin=$B/fuzz_$t
    [ -x "$bin" ] || { echo "fuzz.sh: $bin not built" >&2; exit 2; }
    mkdir -p "$B/corpus/$t" "$B/findings/$t" "tests/fuzz/corpus/$t"
    extra=""
    maxlen=65536
    if [ "$t" = table ]; then
        extra="$B/seed/table"
        maxlen=262144
    fi
    dict=""
    [ -f "tests/fuzz/$t.dict" ] && dict="-dict=tests/fuzz/$t.dict"
    log=$B/fuzz_$t.log
    echo "== fuzz_$t: ${SECS}s"
    # -fork would hide the exec count; one process, stop at the first finding.
    "$bin" -max_total_time="$SECS" -timeout=10 -rss_limit_mb=2048 -max_len=$maxlen \
        -print_final_stats=1 -artifact_prefix="$B/findings/$t/" $dict \
        "$B/corpus/$t" "tests/fuzz/corpus/$t" $extra >"$log" 2>&1
    rc=$?
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1)
    if [ $rc -ne 0 ]; then
        fail=1
        echo "fuzz_$t: FINDING (exit $rc) after ${execs:-?} executions; log $log:"
        grep -E 'ERROR|SUMMARY|runtime error|Test unit written' "$log" | head -8
        summary="$summary
  fuzz_$t: FINDING after ${execs:-?} executions"
    else
        summary="$summary
  fuzz_$t: ${execs:-?} executions in ${SECS} s, $cov, no finding"
    fi
done
echo "fuzz summary:$summary"
exit $fail
