#!/usr/bin/env bats
# cli_summarize.bats - `cavsim summarize` of the sweep of scenarios/short.ini:
# the table and --csv medians checked against the rows (delay and removable
# ratios, removable_runs), an old-format file still summarized, and
# malformed files refused naming file:line: column.
load helper

setup_file() {
    load helper
    short_sweep full "$F/full.csv"
    old_format "$F/full.csv" "$F/old.csv"

    # ---- summarize ----
    record sum "$CAVSIM" summarize "$F/full.csv"
    record sumcsv "$CAVSIM" summarize --csv "$F/full.csv"
    record oldsum "$CAVSIM" summarize --csv "$F/old.csv"
    record oldtxt "$CAVSIM" summarize "$F/old.csv"
    { head -3 "$F/full.csv"; echo "ctm,0.5,0.1,0.3,9,1,none,1,1,abc,1,1,1,1,1,1,1,,,,,1"; } > "$F/mal.csv"
    record mal "$CAVSIM" summarize "$F/mal.csv"
    { head -3 "$F/full.csv"; echo "ctm,0.5,0.1,0.3,9,1,none,1,1,1,1,x,1,1,1,1,1,,,,,1"; } > "$F/mal2.csv"
    record mal2 "$CAVSIM" summarize "$F/mal2.csv"
}

# ---- summarize ----

@test "summarize exits 0" {
    assert_recorded_status sum 0
}

@test "summarize's table shows G 0.5 p_p 0.1 full's median delay ratio, from the rows" {
    want=$(awk -F, '$2 == 0.5 && $3 == 0.1 && $7 == "full" { print $10 }' "$F/full.csv" | median)
    [ -n "$want" ]
    cell=$(printf '%.3f (%3.0f%%)' "$want" "$(awk -v m="$want" 'BEGIN { print 100 * (1 - m) }')")
    run grep -E '^ +0\.5 +0\.1 +3 ' "$F/sum.out"
    assert_success
    # the full column is the last of the five cases, before the paper's column
    run sh -c "grep -E '^ +0\\.5 +0\\.1 +3 ' '$F/sum.out' | head -1 | awk -F'|' '{ print \$6 }'"
    assert_output --partial "$cell"
}

@test "summarize --csv has one row per group" {
    assert_lines_count "$F/sumcsv.out" 21 # 4 combinations x 5 cases, plus the header
}

@test "summarize --csv: 3 runs per group" {
    run sh -c "tail -n +2 '$F/sumcsv.out' | cut -d, -f6 | sort -u"
    assert_output 3
}

@test "summarize --csv: none's median ratio is 1" {
    run sh -c "grep ',none,' '$F/sumcsv.out' | cut -d, -f7 | sort -u"
    assert_output 1
}

@test "summarize --csv: paper's full at G 0.5" {
    run grep -E '^ctm,0.5,0.1,0.3,full,3,.*,80,[^,]*,[0-9]*,,,[0-9]+$' "$F/sumcsv.out"
    assert_success
}

@test "summarize --csv header" {
    run head -1 "$F/sumcsv.out"
    assert_output "plant,G_km,p_p,p_a,case,runs,median_delay_ratio,reduction_pct,median_messages,paper_reduction_pct,median_removable_ratio,removable_runs,median_fuel_ratio,median_co2_ratio,delay_runs"
}

# removable_of G PP CASE: "WANT N_WANT GOT N_GOT": the middle of the group's
# defined removable ratios in the rows and their count, and what summarize
# --csv says (median_removable_ratio, removable_runs).
removable_of() {
    local g=$1 pp=$2 c=$3 vals row
    vals=$(awk -F, -v g="$g" -v pp="$pp" -v c="$c" \
        'NR > 1 && $2 == g && $3 == pp && $7 == c { print $12 }' "$F/full.csv")
    [ "$(echo "$vals" | wc -l)" -eq 3 ] || fail "expected 3 rows of $g $pp $c"
    row=$(grep "^ctm,$g,$pp,0.3,$c," "$F/sumcsv.out")
    [ -n "$row" ] || fail "no summary row of $g $pp $c"
    echo "$(echo "$vals" | median);$(echo "$vals" | grep -c -v '^$' || true);$(echo "$row" | cut -d, -f11,12 | tr , ';')"
}

@test "median removable ratio of G 0.5 p_p 0.1 none = the middle of its defined ones" {
    IFS=';' read -r want n_want got n_got <<< "$(removable_of 0.5 0.1 none)"
    near "$want" "$got" || fail "median of the rows $want, summarize says $got"
}

@test "... removable_runs of G 0.5 p_p 0.1 none = its defined ones" {
    IFS=';' read -r want n_want got n_got <<< "$(removable_of 0.5 0.1 none)"
    [ "$n_got" = "$n_want" ] || fail "removable_runs $n_got, the rows have $n_want"
}

@test "median removable ratio of G 0.5 p_p 0.1 full = the middle of its defined ones" {
    IFS=';' read -r want n_want got n_got <<< "$(removable_of 0.5 0.1 full)"
    near "$want" "$got" || fail "median of the rows $want, summarize says $got"
}

@test "... removable_runs of G 0.5 p_p 0.1 full = its defined ones" {
    IFS=';' read -r want n_want got n_got <<< "$(removable_of 0.5 0.1 full)"
    [ "$n_got" = "$n_want" ] || fail "removable_runs $n_got, the rows have $n_want"
}

@test "median removable ratio of G 1 p_p 0.5 adaptive = the middle of its defined ones" {
    IFS=';' read -r want n_want got n_got <<< "$(removable_of 1 0.5 adaptive)"
    near "$want" "$got" || fail "median of the rows $want, summarize says $got"
}

@test "... removable_runs of G 1 p_p 0.5 adaptive = its defined ones" {
    IFS=';' read -r want n_want got n_got <<< "$(removable_of 1 0.5 adaptive)"
    [ "$n_got" = "$n_want" ] || fail "removable_runs $n_got, the rows have $n_want"
}

@test "median removable ratio of G 1 p_p 0.1 predefined = the middle of its defined ones" {
    IFS=';' read -r want n_want got n_got <<< "$(removable_of 1 0.1 predefined)"
    near "$want" "$got" || fail "median of the rows $want, summarize says $got"
}

@test "... removable_runs of G 1 p_p 0.1 predefined = its defined ones" {
    IFS=';' read -r want n_want got n_got <<< "$(removable_of 1 0.1 predefined)"
    [ "$n_got" = "$n_want" ] || fail "removable_runs $n_got, the rows have $n_want"
}

@test "summarize shows the paper's numbers" {
    run grep -q "full ~80%" "$F/sum.out"
    assert_success
}

@test "summarize table shows the removable block" {
    run grep "median removable ratio" "$F/sum.out"
    assert_success
}

@test "an old-format sweep file still summarizes" {
    assert_recorded_status oldsum 0
}

@test "... with the same delay-ratio columns" {
    cut -d, -f1-10 "$F/oldsum.out" > "$T/a"
    cut -d, -f1-10 "$F/sumcsv.out" > "$T/b"
    [ "$(wc -l < "$T/a")" -eq 21 ]
    assert_same "$T/a" "$T/b"
}

@test "... and the removable medians empty, 0 runs" {
    run sh -c "tail -n +2 '$F/oldsum.out' | cut -d, -f11,12 | sort -u"
    assert_output ",0"
}

@test "... and as a table, saying the column is missing" {
    assert_recorded_status oldtxt 0
    run grep "no removable_ratio column" "$F/oldtxt.out"
    assert_success
}

@test "a malformed sweep file exits 2" {
    assert_recorded_status mal 2
}

@test "... naming file:line: column" {
    assert_one_line "$F/mal.err" 'mal.csv:4: delay_ratio'
}

@test "a non-numeric removable_ratio exits 2 naming file:line: column" {
    assert_recorded_status mal2 2
    assert_one_line "$F/mal2.err" 'mal2.csv:4: removable_ratio'
}
