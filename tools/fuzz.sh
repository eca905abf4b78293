#!/bin/sh
# tools/fuzz.sh -- run every libFuzzer target for a fixed time (driven by `make fuzz`).
#
#   sh tools/fuzz.sh FUZZ_BUILD SECONDS SAW_GEN TARGET...
#
# Each target FUZZ_BUILD/fuzz_<t> runs SECONDS on two corpus folders: FUZZ_BUILD/corpus/<t>
# (the working corpus libFuzzer adds new inputs to; kept between runs) and the committed
# seeds tests/fuzz/corpus/<t> (read only). The table target also gets a freshly generated
# tiny table (tests/fuzz/tiny.ini through SAW_GEN sweep) so its seed always has the current
# schema. A finding (crash, hang > 10 s, leak, ASan/UBSan report, > 2 GB) in saw's code stops
# that target; the input is saved as FUZZ_BUILD/findings/<t>/crash-... and the script exits
# 1 after running the others. A finding inside libhdf5 itself (HDF5 1.10 is not robust to
# corrupt files) is counted and reported but does not fail the run (tests/fuzz/README.md).
# Prints executions per target.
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
    # One process (-fork would hide the exec count), restarted after a finding that lies
    # inside libhdf5 (see below) until the time is used up; any other finding stops it.
    left=$SECS execs=0 hdf5=0 found=0
    : >"$log"
    while [ "$left" -gt 0 ]; do
        t0=$(date +%s)
        "$bin" -max_total_time="$left" -timeout=10 -rss_limit_mb=2048 -max_len=$maxlen \
            -print_final_stats=1 -artifact_prefix="$B/findings/$t/" $dict \
            "$B/corpus/$t" "tests/fuzz/corpus/$t" $extra >"$log.run" 2>&1
        rc=$?
        cat "$log.run" >>"$log"
        n=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log.run" | tail -1)
        execs=$((execs + ${n:-0}))
        left=$((left - ($(date +%s) - t0)))
        [ $rc -eq 0 ] && break
        # A finding whose innermost frame (past sanitizer, libFuzzer and libc frames such as
        # memcpy, malloc -- libFuzzer's > 2 GB malloc check -- or abort) is in
        # libhdf5 is a bug of the HDF5 library on a corrupt file, not of saw: counted,
        # kept under findings/<t>/hdf5/, documented in tests/fuzz/README.md.
        top=$(sed -n '/ERROR: AddressSanitizer\|runtime error\|ERROR: LeakSanitizer\|ERROR: libFuzzer/,$p' "$log.run" |
              grep -E '^ *#[0-9]+ ' |
              grep -vE '__interceptor_|__asan|__sanitizer|__ubsan|__lsan|fuzzer::|/libc\.so|in (raise|abort|__pthread_kill_implementation|malloc|calloc|realloc|free|mem(cpy|move|set|cmp)|str[a-z]*) ' |
              head -1)
        art=$(sed -n 's/.*Test unit written to //p' "$log.run" | tail -1)
        if echo "$top" | grep -q 'libhdf5'; then
            hdf5=$((hdf5 + 1))
            mkdir -p "$B/findings/$t/hdf5"
            [ -n "$art" ] && [ -f "$art" ] && mv "$art" "$B/findings/$t/hdf5/"
            echo "fuzz_$t: inside libhdf5 (not saw's code): $(echo "$top" | sed 's/^ *//' | cut -c1-120)"
            continue
        fi
        found=1
        break
    done
    rm -f "$log.run"
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1)
    extra_note=""
    [ $hdf5 -gt 0 ] && extra_note=", $hdf5 inside libhdf5 (kept in $B/findings/$t/hdf5)"
    if [ $found -ne 0 ]; then
        fail=1
        echo "fuzz_$t: FINDING after $execs executions; log $log:"
        grep -E 'ERROR|SUMMARY|runtime error|Test unit written' "$log" | tail -8
        summary="$summary
  fuzz_$t: FINDING after $execs executions$extra_note"
    else
        summary="$summary
  fuzz_$t: $execs executions in ${SECS} s, $cov, no finding in saw$extra_note"
    fi
done
echo "fuzz summary:$summary"
exit $fail
