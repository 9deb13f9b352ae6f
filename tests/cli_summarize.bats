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
    # columns 1-15 (up to delay_runs): the tail columns follow them
    run sh -c "cut -d, -f1-15 '$F/sumcsv.out' | grep -E '^ctm,0.5,0.1,0.3,full,3,.*,80,[^,]*,[0-9]*,,,[0-9]+\$'"
    assert_success
}

@test "summarize --csv header" {
    run head -1 "$F/sumcsv.out"
    assert_output "plant,G_km,p_p,p_a,case,runs,median_delay_ratio,reduction_pct,median_messages,paper_reduction_pct,median_removable_ratio,removable_runs,median_fuel_ratio,median_co2_ratio,delay_runs,worse_share,worst_run,worst_seed,worst_excess_veh_h,excess_bad_veh_h,tail_runs,median_delay_ratio_lo,median_delay_ratio_hi,median_removable_ratio_lo,median_removable_ratio_hi,median_messages_lo,median_messages_hi,median_fuel_ratio_lo,median_fuel_ratio_hi,median_co2_ratio_lo,median_co2_ratio_hi"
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

# ---- the tail: draws worse than case none of the same draw (issue 24) ----

# tail_csv FILE: summarize --csv FILE into $T/tail.csv
# tail_cell PREFIX COLUMN: the cell of COLUMN (by header name) in the row of
# $T/tail.csv that starts with PREFIX
tail_cell() {
    awk -F, -v p="$1" -v c="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == c) k = i; next }
        index($0, p) == 1 { print (k ? $k : "NO COLUMN") }' "$T/tail.csv"
}

# hand_tail FILE: a hand-made sweep file at G 1.5 (none on runs 0..4 at TTS
# 200 210 205 220 215; adaptive 198, 212 (+2), 205.004 (a tie), 220.5 (+0.5),
# 214, and run 5 at 400 without a none row), its sidecar-less twin at G 0.5
# with a none row on run 5 (a decoy for pairing across grid points)
hand_tail() {
    local rest=",160,1,170,1,0,1,1,1,1,,,,,1"
    {
        echo "plant,G_km,p_p,p_a,run,seed,case,tts_veh_h,tts_min_veh_h,delay_ratio,tts_free_veh_h,removable_ratio,messages,rmse,veh_in,veh_out,queue_end_veh,fuel_kg,co2_kg,fuel_ratio,co2_ratio,wall_s"
        r=0; for t in 200 210 205 220 215; do echo "ctm,1.5,0.1,0.3,$r,$((700 + r)),none,$t$rest"; r=$((r + 1)); done
        r=0; for t in 198 212 205.004 220.5 214 400; do echo "ctm,1.5,0.1,0.3,$r,$((700 + r)),adaptive,$t$rest"; r=$((r + 1)); done
        echo "ctm,0.5,0.1,0.3,5,705,none,100$rest"
        echo "ctm,0.5,0.1,0.3,5,705,adaptive,99$rest"
    } > "$1"
}

@test "summarize --csv of hand-made rows: adaptive worse on 2 of its 5 paired draws" {
    hand_tail "$T/h.csv"
    "$CAVSIM" summarize --csv "$T/h.csv" > "$T/tail.csv"
    [ "$(tail_cell ctm,1.5,0.1,0.3,adaptive, worse_share)" = 0.4 ]
    [ "$(tail_cell ctm,1.5,0.1,0.3,adaptive, tail_runs)" = 5 ]
    [ "$(tail_cell ctm,1.5,0.1,0.3,adaptive, runs)" = 6 ]
}

@test "... its worst draw is run 1 with its seed, +2 veh h; the bad ones total 2.5" {
    hand_tail "$T/h.csv"
    "$CAVSIM" summarize --csv "$T/h.csv" > "$T/tail.csv"
    [ "$(tail_cell ctm,1.5,0.1,0.3,adaptive, worst_run)" = 1 ]
    [ "$(tail_cell ctm,1.5,0.1,0.3,adaptive, worst_seed)" = 701 ]
    [ "$(tail_cell ctm,1.5,0.1,0.3,adaptive, worst_excess_veh_h)" = 2 ]
    [ "$(tail_cell ctm,1.5,0.1,0.3,adaptive, excess_bad_veh_h)" = 2.5 ]
}

@test "... case none says 0 with an empty worst draw; G 0.5 pairs only its own none row" {
    hand_tail "$T/h.csv"
    "$CAVSIM" summarize --csv "$T/h.csv" > "$T/tail.csv"
    run tail_cell ctm,1.5,0.1,0.3,none, worse_share
    assert_output 0
    run sh -c "grep '^ctm,1.5,0.1,0.3,none,' '$T/tail.csv' | cut -d, -f16-21"
    assert_output "0,,,,0,5"
    run sh -c "grep '^ctm,0.5,0.1,0.3,adaptive,' '$T/tail.csv' | cut -d, -f16-21"
    assert_output "0,5,705,-1,0,1"
}

@test "... and the table has the tail block with adaptive's cell" {
    hand_tail "$T/h.csv"
    run "$CAVSIM" summarize "$T/h.csv"
    assert_success
    assert_output --partial "share of draws worse than case none of the same draw by more than 0.01 veh h"
    run sh -c "'$CAVSIM' summarize '$T/h.csv' | grep -E '^ +1\.5 +0\.1 +6 \| 0% \+0\.00 +\| 40% \+2\.50 \(run 1 \+2\.00\)'"
    assert_success
}

@test "summarize --csv's tail of the short sweep agrees with the rows (awk pairs them with none)" {
    "$CAVSIM" summarize --csv "$F/full.csv" > "$T/tail.csv"
    # from the rows: per (G, p_p, case) the share of runs whose TTS exceeds
    # none's of the same run by more than 0.01, the sum of those excesses,
    # and the largest excess with its run and seed
    awk -F, 'NR == FNR { if (FNR > 1 && $7 == "none") none[$2 "," $3 "," $5] = $8; next }
        FNR > 1 && $7 != "none" { k = $2 "," $3 "," $7; e = $8 - none[$2 "," $3 "," $5]; n[k]++
            if (e > 0.01) { w[k]++; s[k] += e }
            if (!(k in best) || e > best[k] || (e == best[k] && $5 < run[k])) { best[k] = e; run[k] = $5; seed[k] = $6 } }
        END { for (k in n) printf "%s %.9g %s %s %.9g %.9g %d\n", k, w[k] / n[k], run[k], seed[k], best[k], s[k], n[k] }' \
        "$F/full.csv" "$F/full.csv" | sort > "$T/want"
    awk -F, 'NR > 1 && $5 != "none" { printf "%s,%s,%s %s %s %s %s %s %s\n", $2, $3, $5, $16, $17, $18, $19, $20, $21 }' \
        "$T/tail.csv" | sort > "$T/got"
    [ "$(wc -l < "$T/want")" -eq 16 ] # 4 grid points x 4 controlled cases
    # the same keys, runs, seeds and counts; the numbers to summarize's 6 digits
    run awk 'NR == FNR { w[$1] = $0; next }
        { split(w[$1], a, " "); if (a[1] != $1 || a[3] != $3 || a[4] != $4 || a[7] != $7) { print "differ: " w[$1] " / " $0; next }
          for (i = 2; i <= 6; i += (i == 2 ? 3 : 1)) { d = a[i] - $i; m = (a[i] < 0 ? -a[i] : a[i]); if (d < 0) d = -d
              if (d > 1e-5 * (m > 1 ? m : 1)) print "differ: " w[$1] " / " $0 } }' "$T/want" "$T/got"
    assert_output ""
    [ "$(wc -l < "$T/got")" -eq 16 ]
}

# ---- intervals and --against (issue 20 item 4) ----

# against_cell PREFIX COLUMN: as tail_cell, in $T/vs.csv
against_cell() {
    awk -F, -v p="$1" -v c="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == c) k = i; next }
        index($0, p) == 1 { print (k ? $k : "NO COLUMN") }' "$T/vs.csv"
}

@test "summarize --against none of hand-made rows: adaptive beats none on 2 of 5 draws, its median TTS difference +0.004" {
    # adaptive - none on runs 0..4: -2, +2, +0.004, +0.5, -1 (run 5 has no
    # none row): median +0.004; below none's by more than 0.01 on runs 0, 4
    hand_tail "$T/h.csv"
    run "$CAVSIM" summarize --against none --csv "$T/h.csv"
    assert_success
    echo "$output" > "$T/vs.csv"
    [ "$(against_cell ctm,1.5,0.1,0.3,adaptive,none, tts_pairs)" = 5 ]
    [ "$(against_cell ctm,1.5,0.1,0.3,adaptive,none, beaten_share)" = 0.4 ]
    [ "$(against_cell ctm,1.5,0.1,0.3,adaptive,none, median_tts_diff_veh_h)" = 0.004 ]
    # every row's delay ratio is 1: the difference is 0 on all 5 draws
    [ "$(against_cell ctm,1.5,0.1,0.3,adaptive,none, median_delay_ratio_diff)" = 0 ]
    [ "$(against_cell ctm,1.5,0.1,0.3,adaptive,none, median_delay_ratio_diff_hi)" = 0 ]
}

@test "... its Wilcoxon test: V = 7.5 of 5 with a tie, normal, p = 1" {
    # |d| 0.004 0.5 1 2 2 ranked 1 2 3 4.5 4.5; the positive ones 1 + 2 + 4.5
    # = 7.5 = E V = 5*6/4: z = 0, p = 1
    hand_tail "$T/h.csv"
    "$CAVSIM" summarize --against none --csv "$T/h.csv" > "$T/vs.csv"
    [ "$(against_cell ctm,1.5,0.1,0.3,adaptive,none, wilcoxon_n)" = 5 ]
    [ "$(against_cell ctm,1.5,0.1,0.3,adaptive,none, wilcoxon_v)" = 7.5 ]
    [ "$(against_cell ctm,1.5,0.1,0.3,adaptive,none, wilcoxon_p)" = 1 ]
    [ "$(against_cell ctm,1.5,0.1,0.3,adaptive,none, wilcoxon_method)" = normal ]
}

@test "... and the other way round: none against adaptive, -0.004, beaten on runs 1 and 3" {
    hand_tail "$T/h.csv"
    "$CAVSIM" summarize --against adaptive --csv "$T/h.csv" > "$T/vs.csv"
    [ "$(against_cell ctm,1.5,0.1,0.3,none,adaptive, median_tts_diff_veh_h)" = -0.004 ]
    [ "$(against_cell ctm,1.5,0.1,0.3,none,adaptive, beaten_share)" = 0.4 ]
    # G 0.5 pairs its own run 5 only: none 100 - adaptive 99 = +1
    [ "$(against_cell ctm,0.5,0.1,0.3,none,adaptive, median_tts_diff_veh_h)" = 1 ]
    [ "$(against_cell ctm,0.5,0.1,0.3,none,adaptive, tts_pairs)" = 1 ]
    run grep -c ',adaptive,adaptive,' "$T/vs.csv"
    assert_output 0
}

@test "... as a table: adaptive's line with the share and the method lines" {
    hand_tail "$T/h.csv"
    run "$CAVSIM" summarize --against none "$T/h.csv"
    assert_success
    assert_output --partial "each case C against none on the same draws"
    run sh -c "'$CAVSIM' summarize --against none '$T/h.csv' | grep -E '^ +1\.5 +0\.1 adaptive +\| \+0\.000 .*\| \+0\.00 \[.*\] \(5\) +\| +40% \| 1 normal\$'"
    assert_success
    run sh -c "'$CAVSIM' summarize --against none '$T/h.csv' | grep -c '^Wilcoxon signed-rank test'"
    assert_output 1
}

@test "summarize --against a case not in the file exits 2 naming it" {
    hand_tail "$T/h.csv"
    run "$CAVSIM" summarize --against full "$T/h.csv"
    assert_failure 2
    assert_output --partial "no row of case full"
}

@test "summarize --against a word that is no case exits 2" {
    hand_tail "$T/h.csv"
    run "$CAVSIM" summarize --against best "$T/h.csv"
    assert_failure 2
    assert_output --partial "not a case: best"
}

@test "summarize --csv: the delay ratio's interval holds its median, the same on a second run" {
    "$CAVSIM" summarize --csv "$F/full.csv" > "$T/a.csv"
    "$CAVSIM" summarize --csv "$F/full.csv" > "$T/b.csv"
    assert_same "$T/a.csv" "$T/b.csv"
    run awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        $c["median_delay_ratio"] != "" && ($c["median_delay_ratio_lo"] > $c["median_delay_ratio"] ||
            $c["median_delay_ratio"] > $c["median_delay_ratio_hi"]) { print "outside: " $0 }
        $5 == "none" && ($c["median_delay_ratio_lo"] != 1 || $c["median_delay_ratio_hi"] != 1) { print "none: " $0 }' "$T/a.csv"
    assert_output ""
}

@test "summarize's table ends with the method of the intervals" {
    run tail -1 "$F/sum.out"
    assert_output --partial "95% intervals: bootstrap percentile of the median, 2000 resamples"
    run grep -c "95% bootstrap intervals of the median delay ratio" "$F/sum.out"
    assert_output 1
}
