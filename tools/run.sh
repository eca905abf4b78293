#!/bin/sh
# make run: the whole story on the default wing, every figure to out/, a short report at the end.
# Each step is a plain saw-gen / saw-sim command; rerun any of them by hand to check a number.
set -eu
B=${SAW_BIN:-build}
OUT=${OUT:-out}
CFG=tables/default.ini
SCN=tables/paper.ini
PY=/usr/bin/python3
mkdir -p "$OUT"

make -s tables >&2
TAB=tables/default.h5

echo "== characteristic speeds (alpha = 2 deg and 0.4 deg)" >&2
$B/saw-gen speeds --config $CFG --alpha-deg 2 --json > "$OUT/speeds_a2.json"
$B/saw-gen speeds --config $CFG --alpha-deg 0.4 --json > "$OUT/speeds_a04.json"

echo "== data of Figs. 2-4" >&2
for f in 2 3 4; do $B/saw-gen curves --figure $f --config $CFG -o "$OUT/fig$f.csv"; done
$PY tools/plot_figures.py --dir "$OUT" >&2

echo "== paper scenario: te, te-reversal, allocate" >&2
for s in te te-reversal allocate; do
    $B/saw-sim run --tables $TAB --scenario $SCN --strategy $s -o "$OUT/run_$s.csv" --json \
        > "$OUT/run_$s.json"
    $PY tools/plot_run.py "$OUT/run_$s.csv" -o "$OUT/fig7_$s.png" >&2
done

echo "== Monte Carlo (200 runs, moderate turbulence)" >&2
$B/saw-sim mc --tables $TAB --scenario $SCN --runs 200 --seed 1 --strategy allocate \
    -o "$OUT/mc.h5" --json > "$OUT/mc.json"
$PY tools/plot_mc.py "$OUT/mc.h5" -o "$OUT/mc" >&2

echo "== validation: table against direct solves" >&2
$B/saw-sim validate --tables $TAB --config $CFG --points 200 --seed 1 --json > "$OUT/validate.json"

$PY tools/plot_table.py $TAB --alpha-deg 2 -o "$OUT/table_M.png" >&2

$PY tools/report.py "$OUT"
