#!/usr/bin/env bats
# cli.bats - the command line: run outputs and their determinism, input
# errors and exit status, and the sweep's resume, refusal, shards, merge and
# summary (delay and removable ratios, also of an old-format file).  Uses
# scenarios/short.ini for speed.
# Expected counts come from the grid of short.ini (G 0.5,1 x p_p 0.1,0.5 x
# p_a 0.3, 3 runs, 5 cases: 12 jobs, 60 rows), not from a run.
# setup_file runs every command once, in order (each step may use the files
# of the ones before), recording its status and output; each test checks one
# thing of what was recorded.
load helper

S=scenarios/short.ini
# 1000 one-hour paper runs x 5 cases in one combination (about 4 s on two
# cores), killed after the first few jobs: it is always caught mid-way.
P="scenarios/paper.ini --set sweep.gap_km=0.5 --set sweep.p_probe=0.1 --runs 1000 --quiet"

# The whole lines of FILE before a kill (a torn last line left out), to FILE.kept.
kept_lines() {
    if [ "$(last_byte "$1")" = '\n' ]; then cp "$1" "$1.kept"; else head -n -1 "$1" > "$1.kept"; fi
}

# Start a paper sweep into FILE, send SIG once 30 rows are there, wait.
signal_sweep() { # signal_sweep SIG FILE
    local sig=$1 f=$2 i=0 pid
    # shellcheck disable=SC2086
    "$CAVSIM" sweep $P --jobs 2 --out "$f" 2> /dev/null &
    pid=$!
    while [ $i -lt 500 ] && { [ ! -f "$f" ] || [ "$(wc -l < "$f")" -lt 30 ]; }; do
        sleep 0.01
        i=$((i + 1))
    done
    kill -s "$sig" $pid 2> /dev/null || true
    local st=0
    wait $pid || st=$?
    echo $st > "$f.status"
    echo $(($(wc -l < "$f") - 1)) > "$f.before"
    kept_lines "$f"
}

setup_file() {
    load helper
    # ---- the expected key set of the sweep of short.ini ----
    for g in 0.5 1; do for pp in 0.1 0.5; do for r in 0 1 2; do
        for c in none predefined adaptive all full; do echo "$g,$pp,0.3,$r,$c"; done
    done; done; done | sort > "$F/keys.expected"

    # ---- run ----
    record run_a "$CAVSIM" run "$S" --seed 3 --case adaptive --out "$F/a"
    record run_n "$CAVSIM" run "$S" --seed 3 --out "$F/n"
    record run_b "$CAVSIM" run "$S" --seed 3 --case adaptive --out "$F/b"
    record run_p "$CAVSIM" run "$F/a/params.ini" --case adaptive --out "$F/p"
    record run_c "$CAVSIM" run "$S" --seed 4 --case adaptive --out "$F/c"
    record sigma130 "$CAVSIM" run scenarios/paper.ini --set sigma=130 --out "$F/x"
    printf '[scenario]\nname = bad\nbogus_key = 1\n' > "$F/bad.ini"
    record badkey "$CAVSIM" run "$F/bad.ini" --out "$F/x"
    record badcase "$CAVSIM" run "$S" --case nonsense --out "$F/x"
    record badopt "$CAVSIM" run "$S" --bogus --out "$F/x"
    record noout "$CAVSIM" run "$S"
    record sumo2km "$CAVSIM" run "$S" --plant sumo --sumo-net build/sumo/freeway.net.xml --out "$F/x"

    # ---- sweep: an uninterrupted reference, resumed once complete ----
    record full "$CAVSIM" sweep "$S" --jobs 2 --quiet --out "$F/full.csv"
    cp "$F/full.csv" "$F/full.before"
    record full_again "$CAVSIM" sweep "$S" --jobs 2 --quiet --out "$F/full.csv"

    # ---- sweep: case none and the draw without waves run once per seed on the
    # CTM (one worker gets every job), against each grid point swept alone ----
    record one_worker "$CAVSIM" sweep "$S" --jobs 1 --quiet --out "$F/one.csv"
    for g in 0.5 1; do for pp in 0.1 0.5; do
        "$CAVSIM" sweep "$S" --set sweep.gap_km=$g --set sweep.p_probe=$pp --jobs 1 --quiet \
            --out "$F/alone_${g}_$pp.csv" || echo "alone $g $pp: exit $?" >> "$F/alone.failed"
    done; done

    # ---- sweep: killed mid-write (a torn last line) and resumed ----
    record cut "$CAVSIM" sweep "$S" --jobs 2 --quiet --stop-after-jobs 5 --out "$F/cut.csv"
    cp "$F/cut.csv" "$F/cut.killed"
    head -n 26 "$F/cut.csv" > "$F/cut.before" # 5 whole jobs x 5 cases + header
    record cut_resume "$CAVSIM" sweep "$S" --jobs 2 --quiet --out "$F/cut.csv"
    record cut0 "$CAVSIM" sweep "$S" --jobs 1 --quiet --stop-after-jobs 0 --out "$F/cut0.csv"
    record cut0_resume "$CAVSIM" sweep "$S" --jobs 1 --quiet --out "$F/cut0.csv"

    # ---- sweep: a real kill (SIGKILL) and an interrupt (SIGTERM), resumed ----
    for sig in KILL TERM; do
        signal_sweep $sig "$F/sig$sig.csv"
        # shellcheck disable=SC2086
        record resume$sig "$CAVSIM" sweep $P --jobs 2 --out "$F/sig$sig.csv"
    done

    # ---- sweep: refusals ----
    record conf "$CAVSIM" sweep "$S" --set sigma=35 --quiet --out "$F/full.csv"
    record conf_seed "$CAVSIM" sweep "$S" --seed 8 --quiet --out "$F/full.csv"
    record conf_grid "$CAVSIM" sweep "$S" --set sweep.gap_km=0.5 --quiet --out "$F/full.csv"
    cp "$F/full.csv" "$F/nometa.csv"
    record nometa "$CAVSIM" sweep "$S" --quiet --out "$F/nometa.csv"
    printf 'a,b\n1,2\n' > "$F/foreign.csv"
    cp "$F/full.csv.meta" "$F/foreign.csv.meta"
    record foreign "$CAVSIM" sweep "$S" --quiet --out "$F/foreign.csv"
    # a sweep file of the format before tts_free_veh_h,removable_ratio (columns 11, 12)
    # and fuel_kg,co2_kg,fuel_ratio,co2_ratio (18-21)
    cut -d, -f1-10,13-17,22- "$F/full.csv" > "$F/old.csv"
    cp "$F/full.csv.meta" "$F/old.csv.meta"
    cp "$F/old.csv" "$F/old.before"
    record old "$CAVSIM" sweep "$S" --quiet --out "$F/old.csv"

    # ---- sweep: more runs on resume ----
    cp "$F/full.csv" "$F/more.csv"
    cp "$F/full.csv.meta" "$F/more.csv.meta"
    record more "$CAVSIM" sweep "$S" --runs 4 --quiet --out "$F/more.csv"

    # ---- sweep: shards and merge ----
    for k in 1 2 3; do
        record shard$k "$CAVSIM" sweep "$S" --jobs 2 --quiet --shard $k/3 --out "$F/shard$k.csv"
    done
    record shard_other "$CAVSIM" sweep "$S" --quiet --shard 2/3 --out "$F/shard1.csv"
    record shard_bad "$CAVSIM" sweep "$S" --quiet --shard 4/3 --out "$F/x.csv"
    record merge "$CAVSIM" merge "$F/merged.csv" "$F/shard1.csv" "$F/shard2.csv" "$F/shard3.csv"
    cp "$F/merged.csv" "$F/merged.before"
    record merged_resume "$CAVSIM" sweep "$S" --quiet --out "$F/merged.csv"
    record merge_twice "$CAVSIM" merge "$F/merged2.csv" "$F/shard1.csv" "$F/shard1.csv"
    record merge_old "$CAVSIM" merge "$F/merged3.csv" "$F/old.csv"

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

# ---- run: outputs, determinism ----

@test "run exits 0" {
    assert_recorded_status run_a 0
}

@test "run writes density.csv" {
    [ -s "$F/a/density.csv" ]
}

@test "run writes estimate.csv" {
    [ -s "$F/a/estimate.csv" ]
}

@test "run writes cavs.csv" {
    [ -s "$F/a/cavs.csv" ]
}

@test "run writes waves.csv" {
    [ -s "$F/a/waves.csv" ]
}

@test "run writes summary.csv" {
    [ -s "$F/a/summary.csv" ]
}

@test "run writes params.ini" {
    [ -s "$F/a/params.ini" ]
}

@test "density.csv has cells x steps rows (20 x 200 + header)" {
    assert_lines_count "$F/a/density.csv" 4001
}

@test "density.csv header" {
    run head -1 "$F/a/density.csv"
    assert_output "t_s,cell,rho_veh_per_km"
}

@test "waves.csv header" {
    run head -1 "$F/a/waves.csv"
    assert_output "t_s,wave,tail_cell,head_cell,head_km,rho_c,source"
}

@test "summary.csv has one row" {
    assert_lines_count "$F/a/summary.csv" 2
}

@test "summary names case and seed" {
    run grep '^short,ctm,adaptive,3,' "$F/a/summary.csv"
    assert_success
}

@test "summary lists the override" {
    run grep ',seed=3,' "$F/a/summary.csv"
    assert_success
}

@test "stdout reports the delay ratio" {
    run grep 'delay ratio' "$F/run_a.out"
    assert_success
}

@test "stdout reports the removable ratio" {
    run grep 'removable ratio' "$F/run_a.out"
    assert_success
}

@test "summary.csv has tts_free_veh_h,removable_ratio after delay_ratio" {
    run grep '^scenario,.*,delay_ratio,tts_free_veh_h,removable_ratio,messages,' "$F/a/summary.csv"
    assert_success
}

@test "run of case none: the same tts_free, removable ratio 1 or empty" {
    assert_recorded_status run_n 0
    run awk -F, -v f="$F/a/summary.csv" '
        BEGIN { getline < f; getline < f; split($0, a, ","); free = a[13] }
        NR == 2 { exit !($13 == free && ($14 == 1 || ($14 == "" && $11 - $13 < 1))) }' "$F/n/summary.csv"
    assert_success
}

@test "same seed gives byte-identical run files" {
    assert_recorded_status run_b 0
    for f in density estimate cavs waves; do
        [ "$(wc -l < "$F/a/$f.csv")" -gt 1 ] || fail "$f.csv has no rows"
        assert_same "$F/a/$f.csv" "$F/b/$f.csv"
    done
}

@test "params.ini redoes the run exactly" {
    assert_recorded_status run_p 0
    for f in density estimate cavs waves; do
        assert_same "$F/a/$f.csv" "$F/p/$f.csv"
    done
}

@test "a different seed gives different densities" {
    assert_recorded_status run_c 0
    run cmp -s "$F/a/density.csv" "$F/c/density.csv"
    assert_failure
}

# ---- run: bad input ----

@test "sigma=130 exits 2" {
    assert_recorded_status sigma130 2
}

@test "sigma=130 message names sigma" {
    run grep sigma "$F/sigma130.err"
    assert_success
}

@test "the message is one line" {
    assert_one_line "$F/sigma130.err"
}

@test "unknown key exits 2" {
    assert_recorded_status badkey 2
}

@test "unknown key names file:line" {
    run grep "bad.ini:3:" "$F/badkey.err"
    assert_success
}

@test "unknown case exits 2" {
    assert_recorded_status badcase 2
}

@test "... in one line listing the five cases" {
    assert_one_line "$F/badcase.err" 'none, predefined, adaptive, all, full'
}

@test "a bad option exits 2" {
    assert_recorded_status badopt 2
}

@test "... in one line, prefixed, naming it" {
    assert_one_line "$F/badopt.err" '^cavsim: run: .*--bogus'
}

@test "missing --out exits 2" {
    assert_recorded_status noout 2
}

@test "--plant sumo on a 2 km scenario with the 5 km --sumo-net exits 2" {
    assert_recorded_status sumo2km 2
}

@test "... naming road_km" {
    run grep road_km "$F/sumo2km.err"
    assert_success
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

# ---- sweep: killed mid-write (a torn last line) and resumed ----

@test "a simulated kill exits 99 (the test hook's _exit)" {
    assert_recorded_status cut 99
}

@test "the killed file ends in a torn line" {
    [ "$(last_byte "$F/cut.killed")" != '\n' ]
}

@test "five whole jobs were written before the kill" {
    assert_lines_count "$F/cut.before" 26
}

@test "resume exits 0" {
    assert_recorded_status cut_resume 0
}

@test "resume reports the torn line" {
    run grep torn "$F/cut_resume.err"
    assert_success
}

@test "resumed sweep has exactly the expected keys, each once" {
    keys "$F/cut.csv" > "$T/keys.cut"
    assert_same "$T/keys.cut" "$F/keys.expected"
}

@test "rows before the kill are kept byte for byte" {
    head -n 26 "$F/cut.csv" > "$T/head"
    assert_same "$T/head" "$F/cut.before"
}

@test "rows before the kill equal the uninterrupted sweep's (but wall_s)" {
    nowall "$F/full.csv" > "$T/full.nowall"
    sed 's/,[^,]*$//' "$F/cut.before" | tail -n +2 | sort > "$T/before.nowall"
    [ "$(wc -l < "$T/before.nowall")" -eq 25 ]
    run comm -23 "$T/before.nowall" "$T/full.nowall"
    assert_output ""
}

@test "the resumed sweep equals the uninterrupted one (but wall_s)" {
    nowall "$F/full.csv" > "$T/full.nowall"
    nowall "$F/cut.csv" > "$T/cut.nowall"
    assert_same "$T/cut.nowall" "$T/full.nowall"
}

@test "a kill inside the first job is resumed too" {
    assert_recorded_status cut0 99
    assert_recorded_status cut0_resume 0
    keys "$F/cut0.csv" > "$T/keys.cut0"
    assert_same "$T/keys.cut0" "$F/keys.expected"
}

# ---- sweep: a real kill (SIGKILL) and an interrupt (SIGTERM) ----

@test "SIGKILL: the process died of it" {
    run cat "$F/sigKILL.csv.status"
    assert_output 137
}

@test "SIGTERM exits 143" {
    run cat "$F/sigTERM.csv.status"
    assert_output 143
}

@test "SIGTERM leaves no torn line" {
    # the file as it was after the signal: whole lines only
    [ "$(last_byte "$F/sigTERM.csv.kept")" = '\n' ]
    n=$(cat "$F/sigTERM.csv.before")
    [ "$(wc -l < "$F/sigTERM.csv.kept")" -eq $((n + 1)) ]
}

@test "SIGKILL caught the sweep mid-way" {
    n=$(cat "$F/sigKILL.csv.before")
    [ "$n" -ge 25 ] && [ "$n" -lt 5000 ]
}

@test "SIGTERM caught the sweep mid-way" {
    n=$(cat "$F/sigTERM.csv.before")
    [ "$n" -ge 25 ] && [ "$n" -lt 5000 ]
}

@test "resume after SIGKILL exits 0" {
    assert_recorded_status resumeKILL 0
}

@test "resume after SIGTERM exits 0" {
    assert_recorded_status resumeTERM 0
}

@test "after SIGKILL: 5000 distinct keys" {
    run sh -c "tail -n +2 '$F/sigKILL.csv' | cut -d, -f2,3,4,5,7 | sort -u | wc -l"
    assert_output 5000
}

@test "after SIGTERM: 5000 distinct keys" {
    run sh -c "tail -n +2 '$F/sigTERM.csv' | cut -d, -f2,3,4,5,7 | sort -u | wc -l"
    assert_output 5000
}

@test "after SIGKILL: 5000 rows, none doubled" {
    assert_lines_count "$F/sigKILL.csv" 5001
}

@test "after SIGTERM: 5000 rows, none doubled" {
    assert_lines_count "$F/sigTERM.csv" 5001
}

@test "after SIGKILL: the rows written before are kept byte for byte" {
    cmp -n "$(wc -c < "$F/sigKILL.csv.kept")" "$F/sigKILL.csv.kept" "$F/sigKILL.csv"
}

@test "after SIGTERM: the rows written before are kept byte for byte" {
    cmp -n "$(wc -c < "$F/sigTERM.csv.kept")" "$F/sigTERM.csv.kept" "$F/sigTERM.csv"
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

# ---- sweep: shards ----

@test "the three shards run" {
    for k in 1 2 3; do assert_recorded_status shard$k 0; done
}

@test "shards are disjoint and cover the sweep" {
    cat "$F/shard1.csv" "$F/shard2.csv" "$F/shard3.csv" | grep -v '^plant,' |
        cut -d, -f2,3,4,5,7 | sort > "$T/keys.shards"
    assert_same "$T/keys.shards" "$F/keys.expected"
}

@test "shard 1/3 holds a third of the jobs" {
    assert_lines_count "$F/shard1.csv" 21
}

@test "shard 2/3 holds a third of the jobs" {
    assert_lines_count "$F/shard2.csv" 21
}

@test "shard 3/3 holds a third of the jobs" {
    assert_lines_count "$F/shard3.csv" 21
}

@test "the union of the shards equals the full sweep (but wall_s)" {
    cat "$F/shard1.csv" "$F/shard2.csv" "$F/shard3.csv" | grep -v '^plant,' |
        sed 's/,[^,]*$//' | sort > "$T/shards.nowall"
    nowall "$F/full.csv" > "$T/full.nowall"
    assert_same "$T/shards.nowall" "$T/full.nowall"
}

@test "resuming a shard file as another shard exits 2" {
    assert_recorded_status shard_other 2
}

@test "--shard 4/3 exits 2" {
    assert_recorded_status shard_bad 2
}

@test "merge exits 0" {
    assert_recorded_status merge 0
}

@test "merged keys equal the full sweep's" {
    keys "$F/merged.csv" > "$T/keys.merged"
    assert_same "$T/keys.merged" "$F/keys.expected"
}

@test "a merged file resumes as complete" {
    assert_recorded_status merged_resume 0
    assert_same "$F/merged.csv" "$F/merged.before"
}

@test "merging a shard twice exits 2" {
    assert_recorded_status merge_twice 2
}

@test "merging an old-format file exits 2 with one line" {
    assert_recorded_status merge_old 2
    assert_one_line "$F/merge_old.err" 'older format'
}

@test "... and writes no output" {
    [ ! -e "$F/merged3.csv" ]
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
    run grep '^ctm,0.5,0.1,0.3,full,3,.*,80,[^,]*,[0-9]*,,$' "$F/sumcsv.out"
    assert_success
}

@test "summarize --csv header" {
    run head -1 "$F/sumcsv.out"
    assert_output "plant,G_km,p_p,p_a,case,runs,median_delay_ratio,reduction_pct,median_messages,paper_reduction_pct,median_removable_ratio,removable_runs,median_fuel_ratio,median_co2_ratio"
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
