#!/usr/bin/env bats
# batch.bats - what long and batch sweeps need: progress that suits a log
# (stderr not a terminal), provenance (--version, FILE.meta, summary.csv,
# params.ini redoing a CTM and a SUMO run byte for byte), and no silent
# recomputation (merge names the CSV typed, --fill-in refuses to start from
# nothing, merge still finds a row in two inputs).
# Bounds come from the rule, not from a run: in a log a progress line comes
# only after a job finished, at most every 30 s or every 10 % of the jobs.
load helper

S=scenarios/short.ini

setup_file() {
    load helper
    # 40 runs x 4 combinations = 160 fast jobs: one line per 16 jobs, at most 10
    record p "$CAVSIM" sweep "$S" --runs 40 --jobs 2 --out "$F/p.csv"
    # slow jobs: 2 jobs of one case over 1000 simulated hours (2 x 10^6 CTM
    # steps, 2.8 s each here; at 600 h they took 1.1 s, and under a second on
    # a quiet machine the rate is rightly in jobs/s): at most a line per
    # finished job, the rate in s per job
    record q "$CAVSIM" sweep "$S" --runs 2 --jobs 1 --set duration_h=1000 --set sweep.cases=none \
        --set sweep.gap_km=0.5 --set sweep.p_probe=0.1 --out "$F/q.csv"
    record v "$CAVSIM" --version
    record r "$CAVSIM" run "$S" --seed 5 --case predefined --out "$F/r"
    record r2 "$CAVSIM" run "$F/r/params.ini" --out "$F/r2"
    # SUMO: 5 km for the network, a non-default step and departure speed
    record u "$CAVSIM" run "$S" --set road_km=5 --seed 2 --case adaptive --plant sumo \
        --sumo-step 0.3 --sumo-depart-speed max --out "$F/u"
    record u2 "$CAVSIM" run "$F/u/params.ini" --out "$F/u2"
    record u3 "$CAVSIM" run "$F/u/params.ini" --case none --plant ctm --out "$F/u3"
    for k in 1 2; do
        record part$k "$CAVSIM" sweep "$S" --shard $k/2 --jobs 1 --quiet --out "$F/part$k.csv"
    done
    record m "$CAVSIM" merge "$F/all.csv" "$F/part1.csv" ... "$F/part2.csv"
    [ -e "$F/all.csv" ] && touch "$F/all.after_missing"
    record f "$CAVSIM" sweep "$S" --fill-in --jobs 1 --out "$F/all.csv"
    [ -e "$F/all.csv" ] && touch "$F/all.after_fill_in"
    record m2 "$CAVSIM" merge "$F/all.csv" "$F/part1.csv" "$F/part2.csv"
    record f2 "$CAVSIM" sweep "$S" --fill-in --jobs 1 --out "$F/all.csv"
    record d "$CAVSIM" merge "$F/dup.csv" "$F/part1.csv" "$F/part2.csv" "$F/part1.csv"
}

version_part() { # version_part 1|2: the version or the commit of --version
    sed 's/^cavsim \([^ ]*\) (commit \(.*\))$/\'"$1"'/' "$F/v.out"
}

# ---- progress in a log ----

@test "fast sweep: at most 10 progress lines in a log" {
    assert_recorded_status p 0
    n=$(grep -c '^sweep: [0-9]*/160 jobs' "$F/p.err" || true)
    [ "$n" -ge 1 ] && [ "$n" -le 10 ] || fail "$n progress lines"
}

@test "fast sweep: no terminal control characters in a log" {
    run grep -c "$(printf '\r')" "$F/p.err"
    assert_output 0
}

@test "fast sweep: the last line says 160/160" {
    run grep '^sweep: 160/160 jobs' "$F/p.err"
    assert_success
}

@test "fast sweep: the rate in jobs/s" {
    run grep '^sweep: 160/160 jobs, [0-9.]* jobs/s,' "$F/p.err"
    assert_success
}

@test "slow sweep: at most one line per finished job" {
    assert_recorded_status q 0
    n=$(grep -c '^sweep: [0-9]*/2 jobs' "$F/q.err" || true)
    [ "$n" -ge 1 ] && [ "$n" -le 2 ] || fail "$n progress lines"
}

@test "slow sweep: the rate in s/job, not 0.0 jobs/s" {
    run grep '^sweep: 2/2 jobs, [0-9.]* s/job,' "$F/q.err"
    assert_success
}

@test "slow sweep: never 0.0 anything" {
    [ -s "$F/q.err" ]
    run grep -c ' 0\.0 ' "$F/q.err"
    assert_output 0
}

# ---- provenance ----

@test "--version: 'cavsim VERSION (commit C)'" {
    assert_recorded_status v 0
    run cat "$F/v.out"
    assert_output --regexp '^cavsim [^ ]+ \(commit ([0-9a-f]+(-dirty)?|unknown)\)$'
}

@test "--version: the commit is this checkout's HEAD" {
    head=$(git rev-parse --short=12 HEAD)
    commit=$(version_part 2)
    [ "${commit%-dirty}" = "$head" ] || fail "--version says $commit, HEAD is $head"
}

@test "FILE.meta records the version" {
    run grep -cx "cavsim_version=$(version_part 1)" "$F/p.csv.meta"
    assert_output 1
}

@test "FILE.meta records the commit" {
    run grep -cx "cavsim_commit=$(version_part 2)" "$F/p.csv.meta"
    assert_output 1
}

@test "summary.csv: cavsim_version is the last column" {
    assert_recorded_status r 0
    run head -1 "$F/r/summary.csv"
    assert_output --regexp ',wall_s,cavsim_version$'
}

@test "summary.csv: it holds version and commit" {
    run tail -1 "$F/r/summary.csv"
    assert_output --partial ",$(version_part 1) $(version_part 2)"
}

@test "params.ini: lines under 200 characters" {
    run awk 'length($0) >= 200' "$F/r/params.ini"
    assert_output ""
    [ "$(wc -l < "$F/r/params.ini")" -gt 50 ]
}

@test "params.ini records the case" {
    run grep -cx '#@run case = predefined' "$F/r/params.ini"
    assert_output 1
}

@test "params.ini records the plant" {
    run grep -cx '#@run plant = ctm' "$F/r/params.ini"
    assert_output 1
}

# same_tables A B: byte-identical per-step tables, each with rows
same_tables() {
    for f in density estimate cavs waves; do
        [ "$(wc -l < "$1/$f.csv")" -gt 1 ] || fail "$1/$f.csv has no rows"
        assert_same "$1/$f.csv" "$2/$f.csv"
    done
}

@test "CTM: 'run DIR/params.ini' alone redoes the run byte for byte" {
    assert_recorded_status r2 0
    same_tables "$F/r" "$F/r2"
}

@test "CTM: ... and its summary, all but overrides, wall time and version" {
    cut -d, -f1-7,9-19 "$F/r/summary.csv" > "$T/s1"
    cut -d, -f1-7,9-19 "$F/r2/summary.csv" > "$T/s2"
    assert_lines_count "$T/s1" 2
    assert_same "$T/s1" "$T/s2"
}

@test "SUMO run exits 0" {
    assert_recorded_status u 0
    [ -s "$F/u/summary.csv" ]
}

@test "params.ini records the plant sumo and its options" {
    grep -qx '#@run plant = sumo' "$F/u/params.ini"
    grep -qx '#@run sumo-step = 0.3' "$F/u/params.ini"
    grep -qx '#@run sumo-depart-speed = max' "$F/u/params.ini"
}

@test "SUMO: 'run DIR/params.ini' alone redoes the run byte for byte" {
    assert_recorded_status u2 0
    same_tables "$F/u" "$F/u2"
}

@test "SUMO: ... on plant sumo, case adaptive" {
    run grep -c '^short,sumo,adaptive,2,' "$F/u2/summary.csv"
    assert_output 1
}

@test "options typed win over the record" {
    assert_recorded_status u3 0
    run grep -c '^short,ctm,none,2,' "$F/u3/summary.csv"
    assert_output 1
}

# ---- merge and fill-in ----

@test "merge of a missing input exits 2" {
    assert_recorded_status part1 0
    assert_recorded_status part2 0
    assert_recorded_status m 2
}

@test "... naming the CSV as typed, not its .meta" {
    run cat "$F/m.err"
    assert_output --regexp '^cavsim: \.\.\.: cannot open'
    refute_output --partial meta
}

@test "... and no output left" {
    [ ! -e "$F/all.after_missing" ]
}

@test "--fill-in into a missing file exits 2" {
    assert_recorded_status f 2
}

@test "... in one line naming the file and --fill-in" {
    assert_one_line "$F/f.err" "^cavsim: $F/all.csv: --fill-in: "
}

@test "... and computes nothing" {
    [ ! -e "$F/all.after_fill_in" ]
}

@test "--fill-in of a complete merge runs nothing" {
    assert_recorded_status m2 0
    assert_recorded_status f2 0
    run grep -c '(0 run now, 12 already there)' "$F/f2.err"
    assert_output 1
}

@test "a row in two inputs: exit 2" {
    assert_recorded_status d 2
}

@test "... naming the later input's first data row" {
    run grep -c "part1.csv:2: row (.*) is already in an earlier input" "$F/d.err"
    assert_output 1
}
