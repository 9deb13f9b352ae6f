#!/usr/bin/env bats
# cli_sweep.bats - `cavsim sweep` of scenarios/short.ini: the rows and keys of
# an uninterrupted sweep, its delay and removable ratios, case none run once
# per seed by one worker, a finished sweep resumed, the refused resumes
# (another scenario, seed, grid, a missing sidecar, a foreign or old-format
# file) and more runs added on resume.
# Expected counts come from the grid of short.ini (G 0.5,1 x p_p 0.1,0.5 x
# p_a 0.3, 3 runs, 5 cases: 12 jobs, 60 rows), not from a run.
load helper

S=scenarios/short.ini

setup_file() {
    load helper
    short_sweep_keys "$F/keys.expected"

    # ---- sweep: an uninterrupted reference, resumed once complete ----
    short_sweep full "$F/full.csv"
    cp "$F/full.csv" "$F/full.before"
    record full_again "$CAVSIM" sweep "$S" --jobs 2 --quiet --out "$F/full.csv"

    # ---- sweep: case none and the draw without waves run once per seed on the
    # CTM (one worker gets every job), against each grid point swept alone ----
    record one_worker "$CAVSIM" sweep "$S" --jobs 1 --quiet --out "$F/one.csv"
    for g in 0.5 1; do for pp in 0.1 0.5; do
        "$CAVSIM" sweep "$S" --set sweep.gap_km=$g --set sweep.p_probe=$pp --jobs 1 --quiet \
            --out "$F/alone_${g}_$pp.csv" || echo "alone $g $pp: exit $?" >> "$F/alone.failed"
    done; done

    # ---- sweep: refusals ----
    record conf "$CAVSIM" sweep "$S" --set sigma=35 --quiet --out "$F/full.csv"
    record conf_seed "$CAVSIM" sweep "$S" --seed 8 --quiet --out "$F/full.csv"
    record conf_grid "$CAVSIM" sweep "$S" --set sweep.gap_km=0.5 --quiet --out "$F/full.csv"
    cp "$F/full.csv" "$F/nometa.csv"
    record nometa "$CAVSIM" sweep "$S" --quiet --out "$F/nometa.csv"
    printf 'a,b\n1,2\n' > "$F/foreign.csv"
    cp "$F/full.csv.meta" "$F/foreign.csv.meta"
    record foreign "$CAVSIM" sweep "$S" --quiet --out "$F/foreign.csv"
    old_format "$F/full.csv" "$F/old.csv"
    cp "$F/old.csv" "$F/old.before"
    record old "$CAVSIM" sweep "$S" --quiet --out "$F/old.csv"

    # ---- sweep: more runs on resume ----
    cp "$F/full.csv" "$F/more.csv"
    cp "$F/full.csv.meta" "$F/more.csv.meta"
    record more "$CAVSIM" sweep "$S" --runs 4 --quiet --out "$F/more.csv"
}

# ---- sweep: an uninterrupted reference ----

@test "sweep exits 0" {
    assert_recorded_status full 0
}

@test "full sweep has exactly the expected keys, each once" {
    [ "$(wc -l < "$F/keys.expected")" -eq 60 ]
    keys "$F/full.csv" > "$T/keys.full"
    assert_same "$T/keys.full" "$F/keys.expected"
}

@test "full sweep header" {
    run head -1 "$F/full.csv"
    assert_output "plant,G_km,p_p,p_a,run,seed,case,tts_veh_h,tts_min_veh_h,delay_ratio,tts_free_veh_h,removable_ratio,messages,rmse,veh_in,veh_out,queue_end_veh,fuel_kg,co2_kg,fuel_ratio,co2_ratio,wall_s"
}

@test "case none has delay ratio 1 (in each of the 12 jobs)" {
    run awk -F, '$7 == "none" { n++; if ($10 != 1) bad++ } END { print n + 0, bad + 0 }' "$F/full.csv"
    assert_output "12 0"
}

# removable_ratio from the rows' own columns: $8 tts, $11 tts_free, $12 removable;
# tts_unc is the tts of the job's none row (same G, p_p, p_a, run: $2-$5).
# Defined (and 1 for none) when tts_unc - tts_free >= 1 veh h, else empty.
# Prints "defined empty bad" for case $2 of file $1.
removable_counts() {
    awk -F, -v c="$2" '
        NR == FNR { if ($7 == "none") unc[$2 "," $3 "," $4 "," $5] = $8; next }
        FNR > 1 && $7 == c {
            u = unc[$2 "," $3 "," $4 "," $5]; cost = u - $11
            if (cost < 1) { if ($12 != "") bad++; else empty++; next }
            want = (c == "none") ? 1 : ($8 - $11) / cost
            d = $12 - want; if ($12 == "" || d > 1e-8 || d < -1e-8) bad++; else defined++
        }
        END { print defined + 0, empty + 0, bad + 0 }' "$1" "$1"
}

@test "case none: removable_ratio = 1 or empty, from its own columns (12 rows)" {
    run removable_counts "$F/full.csv" none
    assert_output --regexp '^[0-9]+ [0-9]+ 0$'
    read -r def emp bad <<< "$output"
    [ $((def + emp)) -eq 12 ]
}

@test "case full: removable_ratio = (tts - tts_free)/(tts_unc - tts_free) or empty (12 rows)" {
    run removable_counts "$F/full.csv" full
    assert_output --regexp '^[0-9]+ [0-9]+ 0$'
    read -r def emp bad <<< "$output"
    [ $((def + emp)) -eq 12 ]
}

@test "case predefined: removable_ratio = (tts - tts_free)/(tts_unc - tts_free) or empty (12 rows)" {
    run removable_counts "$F/full.csv" predefined
    assert_output --regexp '^[0-9]+ [0-9]+ 0$'
    read -r def emp bad <<< "$output"
    [ $((def + emp)) -eq 12 ]
}

@test "short.ini's sweep has both defined and empty removable ratios" {
    [ "$(awk -F, 'NR > 1 && $12 == ""' "$F/full.csv" | wc -l)" -gt 0 ]
    [ "$(awk -F, 'NR > 1 && $12 != ""' "$F/full.csv" | wc -l)" -gt 0 ]
}

@test "every row of a job has the same tts_free" {
    run sh -c "tail -n +2 '$F/full.csv' | cut -d, -f2-5,11 | sort -u | wc -l"
    assert_output 12
}

@test "one worker: rows equal to each grid point swept alone, but wall_s" {
    assert_recorded_status one_worker 0
    [ ! -e "$F/alone.failed" ]
    drop_wall() { awk -F, -v OFS=, '{ $22 = ""; print }' "$@" | sort; }
    drop_wall "$F"/alone_*.csv | grep -v '^plant,' > "$T/alone"
    tail -n +2 "$F/one.csv" | drop_wall > "$T/one"
    [ "$(wc -l < "$T/one")" -eq 60 ]
    assert_same "$T/one" "$T/alone"
}

@test "one worker: case none ran once per seed, its other rows say wall_s 0" {
    # 4 grid points x 3 seeds: each seed's first point runs, the 3 others reuse
    run awk -F, '$7 == "none" { n++; if ($22 == 0) z++ } END { print n + 0, z + 0 }' "$F/one.csv"
    assert_output "12 9"
    run awk -F, 'NR > 1 && $7 != "none" && $22 == 0' "$F/one.csv"
    assert_output ""
}

@test "resuming a finished sweep exits 0" {
    assert_recorded_status full_again 0
}

@test "... and changes nothing" {
    assert_same "$F/full.csv" "$F/full.before"
}

# ---- sweep: refusals ----

@test "resume with another scenario (sigma=35) exits 2" {
    assert_recorded_status conf 2
}

@test "... with a one-line message" {
    assert_one_line "$F/conf.err"
}

@test "... and leaves the file alone" {
    assert_same "$F/full.csv" "$F/full.before"
}

@test "resume with another base seed exits 2" {
    assert_recorded_status conf_seed 2
}

@test "resume with another grid exits 2" {
    assert_recorded_status conf_grid 2
}

@test "a file without its sidecar is refused with 2" {
    assert_recorded_status nometa 2
}

@test "a foreign header is refused with 2" {
    assert_recorded_status foreign 2
}

@test "resuming into an old-format sweep file exits 2" {
    assert_recorded_status old 2
}

@test "... with one line naming the file and the older format" {
    assert_one_line "$F/old.err" 'old.csv:1: .*older format'
}

@test "... and leaves the old file alone" {
    assert_same "$F/old.csv" "$F/old.before"
}

# ---- sweep: more runs on resume ----

@test "adding a run on resume exits 0" {
    assert_recorded_status more 0
}

@test "... and adds 4 combinations x 5 cases rows" {
    assert_lines_count "$F/more.csv" 81
}
