#!/bin/sh
# test_batch.sh - what long and batch sweeps need: progress that suits a
# log (stderr not a terminal), provenance (--version, FILE.meta,
# summary.csv, params.ini redoing a CTM and a SUMO run byte for byte), and
# no silent recomputation (merge names the CSV typed, --fill-in refuses to
# start from nothing, merge still finds a row in two inputs).
# Bounds come from the rule, not from a run: in a log a progress line comes
# only after a job finished, at most every 30 s or every 10 % of the jobs.
cd "$(dirname "$0")/.." || exit 1
. tests/lib.sh batch
S=scenarios/short.ini

# ---- progress in a log ----
# 40 runs x 4 combinations = 160 fast jobs: one line per 16 jobs, at most 10
"$CAVSIM" sweep "$S" --runs 40 --jobs 2 --out "$T/p.csv" 2> "$T/p.err"
n=$(grep -c '^sweep: [0-9]*/160 jobs' "$T/p.err")
check "fast sweep: at most 10 progress lines in a log ($n)" [ "$n" -ge 1 ] && [ "$n" -le 10 ]
check "fast sweep: no terminal control characters in a log" sh -c "! grep -q \"$(printf '\r')\" '$T/p.err'"
check "fast sweep: the last line says 160/160" grep -q '^sweep: 160/160 jobs' "$T/p.err"
check "fast sweep: the rate in jobs/s" grep -q '^sweep: 160/160 jobs, [0-9.]* jobs/s,' "$T/p.err"
# slow jobs: 2 jobs of one case over 600 simulated hours (2 x 170 000 CTM
# steps, over a second each): at most a line per finished job, the rate in
# s per job
"$CAVSIM" sweep "$S" --runs 2 --jobs 1 --set duration_h=600 --set sweep.cases=none \
    --set sweep.gap_km=0.5 --set sweep.p_probe=0.1 --out "$T/q.csv" 2> "$T/q.err"
n=$(grep -c '^sweep: [0-9]*/2 jobs' "$T/q.err")
check "slow sweep: at most one line per finished job ($n)" [ "$n" -ge 1 ] && [ "$n" -le 2 ]
check "slow sweep: the rate in s/job, not 0.0 jobs/s" grep -q '^sweep: 2/2 jobs, [0-9.]* s/job,' "$T/q.err"
check "slow sweep: never 0.0 anything" sh -c "! grep -q ' 0\.0 ' '$T/q.err'"

# ---- provenance ----
"$CAVSIM" --version > "$T/v.out"
check "--version: 'cavsim VERSION (commit C)'" grep -qE '^cavsim [^ ]+ \(commit [0-9a-f]+(-dirty)?|unknown\)$' "$T/v.out"
ver=$(sed 's/^cavsim \([^ ]*\) (commit \(.*\))$/\1/' "$T/v.out")
commit=$(sed 's/^cavsim \([^ ]*\) (commit \(.*\))$/\2/' "$T/v.out")
if git rev-parse --short=12 HEAD > "$T/head" 2> /dev/null; then
    check "--version: the commit is this checkout's HEAD" [ "${commit%-dirty}" = "$(cat "$T/head")" ]
fi
check "FILE.meta records the version" grep -qx "cavsim_version=$ver" "$T/p.csv.meta"
check "FILE.meta records the commit" grep -qx "cavsim_commit=$commit" "$T/p.csv.meta"
"$CAVSIM" run "$S" --seed 5 --case predefined --out "$T/r" > /dev/null 2>&1
check "summary.csv: cavsim_version is the last column" \
    sh -c "head -1 '$T/r/summary.csv' | grep -q ',wall_s,cavsim_version\$'"
check "summary.csv: it holds version and commit" \
    sh -c "tail -1 '$T/r/summary.csv' | grep -q ',$ver $commit\$'"
check "params.ini: lines under 200 characters" awk 'length($0) >= 200 { exit 1 }' "$T/r/params.ini"
check "params.ini records the case" grep -qx '#@run case = predefined' "$T/r/params.ini"
check "params.ini records the plant" grep -qx '#@run plant = ctm' "$T/r/params.ini"
same() { # same A B: byte-identical per-step tables
    for f in density estimate cavs waves; do cmp -s "$1/$f.csv" "$2/$f.csv" || return 1; done
}
"$CAVSIM" run "$T/r/params.ini" --out "$T/r2" > /dev/null 2>&1
check "CTM: 'run DIR/params.ini' alone redoes the run byte for byte" same "$T/r" "$T/r2"
cut -d, -f1-7,9-19 "$T/r/summary.csv" > "$T/s1"
cut -d, -f1-7,9-19 "$T/r2/summary.csv" > "$T/s2"
check "CTM: ... and its summary, all but overrides, wall time and version" cmp -s "$T/s1" "$T/s2"
# SUMO: 5 km for the network, a non-default step and departure speed
"$CAVSIM" run "$S" --set road_km=5 --seed 2 --case adaptive --plant sumo --sumo-step 0.3 \
    --sumo-depart-speed max --out "$T/u" > /dev/null 2>&1
check "SUMO run exits 0" [ -s "$T/u/summary.csv" ]
check "params.ini records the plant sumo and its options" \
    sh -c "grep -qx '#@run plant = sumo' '$T/u/params.ini' && grep -qx '#@run sumo-step = 0.3' '$T/u/params.ini' && grep -qx '#@run sumo-depart-speed = max' '$T/u/params.ini'"
"$CAVSIM" run "$T/u/params.ini" --out "$T/u2" > /dev/null 2>&1
check "SUMO: 'run DIR/params.ini' alone redoes the run byte for byte" same "$T/u" "$T/u2"
check "SUMO: ... on plant sumo, case adaptive" grep -q '^short,sumo,adaptive,2,' "$T/u2/summary.csv"
"$CAVSIM" run "$T/u/params.ini" --case none --plant ctm --out "$T/u3" > /dev/null 2>&1
check "options typed win over the record" grep -q '^short,ctm,none,2,' "$T/u3/summary.csv"

# ---- merge and fill-in ----
for k in 1 2; do
    "$CAVSIM" sweep "$S" --shard $k/2 --jobs 1 --quiet --out "$T/part$k.csv"
done
"$CAVSIM" merge "$T/all.csv" "$T/part1.csv" ... "$T/part2.csv" > /dev/null 2> "$T/m.err"
check "merge of a missing input exits 2" [ $? -eq 2 ]
check "... naming the CSV as typed, not its .meta" \
    sh -c "grep -q '^cavsim: \.\.\.: cannot open' '$T/m.err' && ! grep -q 'meta' '$T/m.err'"
check "... and no output left" [ ! -e "$T/all.csv" ]
"$CAVSIM" sweep "$S" --fill-in --jobs 1 --out "$T/all.csv" > /dev/null 2> "$T/f.err"
check "--fill-in into a missing file exits 2" [ $? -eq 2 ]
check "... in one line naming the file and --fill-in" \
    sh -c "[ \$(wc -l < '$T/f.err') -eq 1 ] && grep -q '^cavsim: $T/all.csv: --fill-in: ' '$T/f.err'"
check "... and computes nothing" [ ! -e "$T/all.csv" ]
"$CAVSIM" merge "$T/all.csv" "$T/part1.csv" "$T/part2.csv"
"$CAVSIM" sweep "$S" --fill-in --jobs 1 --out "$T/all.csv" > /dev/null 2> "$T/f2.err"
check "--fill-in of a complete merge runs nothing" grep -q '(0 run now, 12 already there)' "$T/f2.err"
"$CAVSIM" merge "$T/dup.csv" "$T/part1.csv" "$T/part2.csv" "$T/part1.csv" 2> "$T/d.err"
check "a row in two inputs: exit 2" [ $? -eq 2 ]
check "... naming the later input's first data row" grep -q "part1.csv:2: row (.*) is already in an earlier input" "$T/d.err"
finish batch
