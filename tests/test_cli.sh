#!/bin/sh
# test_cli.sh - the command line: run outputs and their determinism, input
# errors and exit status, and the sweep's resume, refusal, shards, merge and
# summary (delay and removable ratios, also of an old-format file).  Uses
# $CAVSIM (build/cavsim) and scenarios/short.ini for speed.
# Expected counts come from the grid of short.ini (G 0.5,1 x p_p 0.1,0.5 x
# p_a 0.3, 3 runs, 5 cases: 12 jobs, 60 rows), not from a run.
cd "$(dirname "$0")/.." || exit 1
. tests/lib.sh cli
S=scenarios/short.ini

# ---- the expected key set of the sweep of short.ini ----
for g in 0.5 1; do for pp in 0.1 0.5; do for r in 0 1 2; do
    for c in none predefined adaptive all full; do echo "$g,$pp,0.3,$r,$c"; done
done; done; done | sort > "$T/keys.expected"
n_expected=$(wc -l < "$T/keys.expected")
[ "$n_expected" -eq 60 ] || bad "expected key set has 60 keys"

keys() { # the (G,p_p,p_a,run,case) keys of a sweep file, sorted, with repeats
    tail -n +2 "$1" | cut -d, -f2,3,4,5,7 | sort
}
nowall() { # rows without the last column (wall_s), sorted
    tail -n +2 "$1" | sed 's/,[^,]*$//' | sort
}

# ---- run: outputs, determinism ----
"$CAVSIM" run "$S" --seed 3 --case adaptive --out "$T/a" > "$T/a.out" 2> "$T/a.err"
check "run exits 0" [ $? -eq 0 ]
for f in density estimate cavs waves summary; do
    check "run writes $f.csv" [ -s "$T/a/$f.csv" ]
done
check "run writes params.ini" [ -s "$T/a/params.ini" ]
# 20 cells x 200 steps of short.ini, plus the header
check "density.csv has cells x steps rows" [ "$(wc -l < "$T/a/density.csv")" -eq 4001 ]
check "density.csv header" [ "$(head -1 "$T/a/density.csv")" = "t_s,cell,rho_veh_per_km" ]
check "waves.csv header" \
    [ "$(head -1 "$T/a/waves.csv")" = "t_s,wave,tail_cell,head_cell,head_km,rho_c,source" ]
check "summary.csv has one row" [ "$(wc -l < "$T/a/summary.csv")" -eq 2 ]
check "summary names case and seed" grep -q '^short,ctm,adaptive,3,' "$T/a/summary.csv"
check "summary lists the override" grep -q ',seed=3,' "$T/a/summary.csv"
check "stdout reports the delay ratio" grep -q 'delay ratio' "$T/a.out"
check "stdout reports the removable ratio" grep -q 'removable ratio' "$T/a.out"
check "summary.csv has tts_free_veh_h,removable_ratio after delay_ratio" \
    grep -q '^scenario,.*,delay_ratio,tts_free_veh_h,removable_ratio,messages,' "$T/a/summary.csv"
"$CAVSIM" run "$S" --seed 3 --out "$T/n" > /dev/null 2>&1
check "run of case none: the same tts_free, removable ratio 1 or empty" awk -F, -v f="$T/a/summary.csv" '
    BEGIN { getline < f; getline < f; split($0, a, ","); free = a[13] }
    NR == 2 { exit !($13 == free && ($14 == 1 || ($14 == "" && $11 - $13 < 1))) }' "$T/n/summary.csv"

"$CAVSIM" run "$S" --seed 3 --case adaptive --out "$T/b" > /dev/null 2>&1
same=1
for f in density estimate cavs waves; do cmp -s "$T/a/$f.csv" "$T/b/$f.csv" || same=0; done
check "same seed gives byte-identical run files" [ $same -eq 1 ]
"$CAVSIM" run "$T/a/params.ini" --case adaptive --out "$T/p" > /dev/null 2>&1
same=1
for f in density estimate cavs waves; do cmp -s "$T/a/$f.csv" "$T/p/$f.csv" || same=0; done
check "params.ini redoes the run exactly" [ $same -eq 1 ]
"$CAVSIM" run "$S" --seed 4 --case adaptive --out "$T/c" > /dev/null 2>&1
check "a different seed gives different densities" \
    sh -c "! cmp -s '$T/a/density.csv' '$T/c/density.csv'"

# ---- run: bad input ----
"$CAVSIM" run scenarios/paper.ini --set sigma=130 --out "$T/x" > /dev/null 2> "$T/x.err"
check "sigma=130 exits 2" [ $? -eq 2 ]
check "sigma=130 message names sigma" grep -q sigma "$T/x.err"
check "the message is one line" [ "$(wc -l < "$T/x.err")" -eq 1 ]
printf '[scenario]\nname = bad\nbogus_key = 1\n' > "$T/bad.ini"
"$CAVSIM" run "$T/bad.ini" --out "$T/x" > /dev/null 2> "$T/bad.err"
check "unknown key exits 2" [ $? -eq 2 ]
check "unknown key names file:line" grep -q "bad.ini:3:" "$T/bad.err"
"$CAVSIM" run "$S" --case nonsense --out "$T/x" > /dev/null 2> "$T/case.err"
check "unknown case exits 2" [ $? -eq 2 ]
check "... in one line listing the five cases" \
    sh -c "[ \$(wc -l < '$T/case.err') -eq 1 ] && grep -q 'none, predefined, adaptive, all, full' '$T/case.err'"
"$CAVSIM" run "$S" --bogus --out "$T/x" > /dev/null 2> "$T/opt.err"
check "a bad option exits 2" [ $? -eq 2 ]
check "... in one line, prefixed, naming it" \
    sh -c "[ \$(wc -l < '$T/opt.err') -eq 1 ] && grep -q '^cavsim: run: .*--bogus' '$T/opt.err'"
"$CAVSIM" run "$S" > /dev/null 2>&1
check "missing --out exits 2" [ $? -eq 2 ]
"$CAVSIM" run "$S" --plant sumo --sumo-net build/sumo/freeway.net.xml --out "$T/x" > /dev/null 2> "$T/sumo.err"
check "--plant sumo on a 2 km scenario with the 5 km --sumo-net exits 2" [ $? -eq 2 ]
check "... naming road_km" grep -q "road_km" "$T/sumo.err"

# ---- sweep: an uninterrupted reference ----
"$CAVSIM" sweep "$S" --jobs 2 --quiet --out "$T/full.csv"
check "sweep exits 0" [ $? -eq 0 ]
keys "$T/full.csv" > "$T/keys.full"
check "full sweep has exactly the expected keys, each once" cmp -s "$T/keys.full" "$T/keys.expected"
check "full sweep header" [ "$(head -1 "$T/full.csv")" = \
    "plant,G_km,p_p,p_a,run,seed,case,tts_veh_h,tts_min_veh_h,delay_ratio,tts_free_veh_h,removable_ratio,messages,rmse,veh_in,veh_out,queue_end_veh,fuel_kg,co2_kg,fuel_ratio,co2_ratio,wall_s" ]
check "case none has delay ratio 1" \
    sh -c "[ \"\$(tail -n +2 '$T/full.csv' | awk -F, '\$7 == \"none\" && \$10 != 1' | wc -l)\" -eq 0 ]"
# removable_ratio from the rows' own columns: $8 tts, $11 tts_free, $12 removable;
# tts_unc is the tts of the job's none row (same G, p_p, p_a, run: $2-$5).
# Defined (and 1 for none) when tts_unc - tts_free >= 1 veh h, else empty.
removable_ok() { # removable_ok FILE CASE: exit 1 on a bad row; "defined empty" in $T/n.CASE
    awk -F, -v c="$2" '
        NR == FNR { if ($7 == "none") unc[$2 "," $3 "," $4 "," $5] = $8; next }
        FNR > 1 && $7 == c {
            u = unc[$2 "," $3 "," $4 "," $5]; cost = u - $11
            if (cost < 1) { if ($12 != "") bad++; else empty++; next }
            want = (c == "none") ? 1 : ($8 - $11) / cost
            d = $12 - want; if ($12 == "" || d > 1e-8 || d < -1e-8) bad++; else defined++
        }
        END { print defined + 0, empty + 0; exit bad > 0 }' "$1" "$1" > "$T/n.$2"
}
for c in none full predefined; do
    removable_ok "$T/full.csv" $c
    rc=$?
    check "case $c: removable_ratio = (tts - tts_free)/(tts_unc - tts_free) or empty ($(cat "$T/n.$c") defined, empty)" \
        [ $rc -eq 0 ]
done
check "short.ini's sweep has both defined and empty removable ratios" \
    sh -c "[ \"\$(awk -F, 'NR > 1 && \$12 == \"\"' '$T/full.csv' | wc -l)\" -gt 0 ] && \
        [ \"\$(awk -F, 'NR > 1 && \$12 != \"\"' '$T/full.csv' | wc -l)\" -gt 0 ]"
check "every row of a job has the same tts_free" \
    sh -c "[ \"\$(tail -n +2 '$T/full.csv' | cut -d, -f2-5,11 | sort -u | wc -l)\" -eq 12 ]"
cp "$T/full.csv" "$T/full.before"
"$CAVSIM" sweep "$S" --jobs 2 --quiet --out "$T/full.csv"
check "resuming a finished sweep exits 0" [ $? -eq 0 ]
check "... and changes nothing" cmp -s "$T/full.csv" "$T/full.before"

# ---- sweep: killed mid-write (a torn last line) and resumed ----
"$CAVSIM" sweep "$S" --jobs 2 --quiet --stop-after-jobs 5 --out "$T/cut.csv" 2> /dev/null
check "a simulated kill exits non-zero" [ $? -ne 0 ]
check "the killed file ends in a torn line" \
    sh -c "[ \"\$(tail -c 1 '$T/cut.csv' | od -An -c | tr -d ' ')\" != '\\n' ]"
# whole jobs written before the kill: 5 jobs x 5 cases, plus the header
head -n 26 "$T/cut.csv" > "$T/cut.before"
check "five whole jobs were written before the kill" [ "$(wc -l < "$T/cut.before")" -eq 26 ]
"$CAVSIM" sweep "$S" --jobs 2 --quiet --out "$T/cut.csv" 2> "$T/resume.err"
check "resume exits 0" [ $? -eq 0 ]
check "resume reports the torn line" grep -q "torn" "$T/resume.err"
keys "$T/cut.csv" > "$T/keys.cut"
check "resumed sweep has exactly the expected keys, each once" \
    cmp -s "$T/keys.cut" "$T/keys.expected"
check "rows before the kill are kept byte for byte" \
    sh -c "head -n 26 '$T/cut.csv' | cmp -s - '$T/cut.before'"
nowall "$T/full.csv" > "$T/full.nowall"
sed 's/,[^,]*$//' "$T/cut.before" | tail -n +2 | sort > "$T/before.nowall"
check "rows before the kill equal the uninterrupted sweep's (but wall_s)" \
    sh -c "[ -z \"\$(comm -23 '$T/before.nowall' '$T/full.nowall')\" ]"
nowall "$T/cut.csv" > "$T/cut.nowall"
check "the resumed sweep equals the uninterrupted one (but wall_s)" \
    cmp -s "$T/cut.nowall" "$T/full.nowall"
"$CAVSIM" sweep "$S" --jobs 1 --quiet --stop-after-jobs 0 --out "$T/cut0.csv" 2> /dev/null
"$CAVSIM" sweep "$S" --jobs 1 --quiet --out "$T/cut0.csv" 2> /dev/null
keys "$T/cut0.csv" > "$T/keys.cut0"
check "a kill inside the first job is resumed too" cmp -s "$T/keys.cut0" "$T/keys.expected"

# ---- sweep: a real kill (SIGKILL) and an interrupt (SIGTERM) ----
# 1000 one-hour paper runs x 5 cases in one combination (about 4 s on two
# cores), killed after the first few jobs: it is always caught mid-way.
P="scenarios/paper.ini --set sweep.gap_km=0.5 --set sweep.p_probe=0.1 --runs 1000 --quiet"
for sig in KILL TERM; do
    f="$T/sig$sig.csv"
    # shellcheck disable=SC2086
    "$CAVSIM" sweep $P --jobs 2 --out "$f" 2> /dev/null &
    pid=$!
    i=0
    while [ $i -lt 500 ] && { [ ! -f "$f" ] || [ "$(wc -l < "$f")" -lt 30 ]; }; do
        sleep 0.01; i=$((i + 1))
    done
    kill -s $sig $pid 2> /dev/null
    wait $pid
    st=$?
    if [ $sig = TERM ]; then
        check "SIGTERM exits 143" [ $st -eq 143 ]
        check "SIGTERM leaves no torn line" \
            sh -c "[ \"\$(tail -c 1 '$f' | od -An -c | tr -d ' ')\" = '\\n' ]"
    else
        check "SIGKILL: the process died of it" [ $st -eq 137 ]
    fi
    n_before=$(($(wc -l < "$f") - 1))
    check "SIG$sig caught the sweep mid-way ($n_before of 5000 rows)" \
        [ "$n_before" -ge 25 -a "$n_before" -lt 5000 ]
    # the whole lines written before the signal must survive the resume
    if [ "$(tail -c 1 "$f" | od -An -c | tr -d ' ')" = '\n' ]; then
        cp "$f" "$f.kept"
    else
        head -n -1 "$f" > "$f.kept"
    fi
    # shellcheck disable=SC2086
    "$CAVSIM" sweep $P --jobs 2 --out "$f" 2> /dev/null
    check "resume after SIG$sig ($n_before rows before) exits 0" [ $? -eq 0 ]
    n_keys=$(keys "$f" | uniq | wc -l)
    n_rows=$(($(wc -l < "$f") - 1))
    check "after SIG$sig: 5000 distinct keys" [ "$n_keys" -eq 5000 ]
    check "after SIG$sig: 5000 rows, none doubled" [ "$n_rows" -eq 5000 ]
    check "after SIG$sig: the rows written before are kept byte for byte" \
        cmp -s -n "$(wc -c < "$f.kept")" "$f.kept" "$f"
done

# ---- sweep: refusals ----
cp "$T/full.csv" "$T/full.before"
"$CAVSIM" sweep "$S" --set sigma=35 --quiet --out "$T/full.csv" > /dev/null 2> "$T/conf.err"
check "resume with another scenario (sigma=35) exits 2" [ $? -eq 2 ]
check "... with a one-line message" [ "$(wc -l < "$T/conf.err")" -eq 1 ]
check "... and leaves the file alone" cmp -s "$T/full.csv" "$T/full.before"
"$CAVSIM" sweep "$S" --seed 8 --quiet --out "$T/full.csv" > /dev/null 2>&1
check "resume with another base seed exits 2" [ $? -eq 2 ]
"$CAVSIM" sweep "$S" --set sweep.gap_km=0.5 --quiet --out "$T/full.csv" > /dev/null 2>&1
check "resume with another grid exits 2" [ $? -eq 2 ]
cp "$T/full.csv" "$T/nometa.csv"
"$CAVSIM" sweep "$S" --quiet --out "$T/nometa.csv" > /dev/null 2>&1
check "a file without its sidecar is refused with 2" [ $? -eq 2 ]
printf 'a,b\n1,2\n' > "$T/foreign.csv"
cp "$T/full.csv.meta" "$T/foreign.csv.meta"
"$CAVSIM" sweep "$S" --quiet --out "$T/foreign.csv" > /dev/null 2>&1
check "a foreign header is refused with 2" [ $? -eq 2 ]
# a sweep file of the format before tts_free_veh_h,removable_ratio (columns 11, 12)
# and fuel_kg,co2_kg,fuel_ratio,co2_ratio (18-21)
cut -d, -f1-10,13-17,22- "$T/full.csv" > "$T/old.csv"
cp "$T/full.csv.meta" "$T/old.csv.meta"
cp "$T/old.csv" "$T/old.before"
"$CAVSIM" sweep "$S" --quiet --out "$T/old.csv" > /dev/null 2> "$T/old.err"
check "resuming into an old-format sweep file exits 2" [ $? -eq 2 ]
check "... with one line naming the file and the older format" \
    sh -c "[ \$(wc -l < '$T/old.err') -eq 1 ] && grep -q 'old.csv:1: .*older format' '$T/old.err'"
check "... and leaves the file alone" cmp -s "$T/old.csv" "$T/old.before"

# ---- sweep: more runs on resume ----
cp "$T/full.csv" "$T/more.csv"
cp "$T/full.csv.meta" "$T/more.csv.meta"
"$CAVSIM" sweep "$S" --runs 4 --quiet --out "$T/more.csv"
check "adding a run on resume exits 0" [ $? -eq 0 ]
check "... and adds 4 combinations x 5 cases rows" [ "$(wc -l < "$T/more.csv")" -eq 81 ]

# ---- sweep: shards ----
for k in 1 2 3; do
    "$CAVSIM" sweep "$S" --jobs 2 --quiet --shard $k/3 --out "$T/shard$k.csv" || bad "shard $k/3 runs"
done
cat "$T/shard1.csv" "$T/shard2.csv" "$T/shard3.csv" | grep -v '^plant,' | cut -d, -f2,3,4,5,7 \
    | sort > "$T/keys.shards"
check "shards are disjoint and cover the sweep" cmp -s "$T/keys.shards" "$T/keys.expected"
for k in 1 2 3; do
    check "shard $k/3 holds a third of the jobs" [ "$(wc -l < "$T/shard$k.csv")" -eq 21 ]
done
cat "$T/shard1.csv" "$T/shard2.csv" "$T/shard3.csv" | grep -v '^plant,' | sed 's/,[^,]*$//' \
    | sort > "$T/shards.nowall"
check "the union of the shards equals the full sweep (but wall_s)" \
    cmp -s "$T/shards.nowall" "$T/full.nowall"
"$CAVSIM" sweep "$S" --quiet --shard 2/3 --out "$T/shard1.csv" > /dev/null 2>&1
check "resuming a shard file as another shard exits 2" [ $? -eq 2 ]
"$CAVSIM" sweep "$S" --quiet --shard 4/3 --out "$T/x.csv" > /dev/null 2>&1
check "--shard 4/3 exits 2" [ $? -eq 2 ]
"$CAVSIM" merge "$T/merged.csv" "$T/shard1.csv" "$T/shard2.csv" "$T/shard3.csv"
check "merge exits 0" [ $? -eq 0 ]
check "merged keys equal the full sweep's" sh -c "[ \"\$(tail -n +2 '$T/merged.csv' | \
    cut -d, -f2,3,4,5,7 | sort)\" = \"\$(cat '$T/keys.expected')\" ]"
cp "$T/merged.csv" "$T/merged.before"
"$CAVSIM" sweep "$S" --quiet --out "$T/merged.csv"
check "a merged file resumes as complete" cmp -s "$T/merged.csv" "$T/merged.before"
"$CAVSIM" merge "$T/merged2.csv" "$T/shard1.csv" "$T/shard1.csv" > /dev/null 2>&1
check "merging a shard twice exits 2" [ $? -eq 2 ]
"$CAVSIM" merge "$T/merged3.csv" "$T/old.csv" > /dev/null 2> "$T/mold.err"
rc=$?
check "merging an old-format file exits 2 with one line" \
    sh -c "[ $rc -eq 2 ] && [ \$(wc -l < '$T/mold.err') -eq 1 ] && grep -q 'older format' '$T/mold.err'"
check "... and writes no output" [ ! -e "$T/merged3.csv" ]

# ---- summarize ----
"$CAVSIM" summarize "$T/full.csv" > "$T/sum.txt"
check "summarize exits 0" [ $? -eq 0 ]
check "summarize shows the paper's numbers" grep -q "full ~80%" "$T/sum.txt"
"$CAVSIM" summarize --csv "$T/full.csv" > "$T/sum.csv"
# 4 combinations x 5 cases groups, plus the header
check "summarize --csv has one row per group" [ "$(wc -l < "$T/sum.csv")" -eq 21 ]
check "summarize --csv: 3 runs per group" \
    sh -c "[ \"\$(tail -n +2 '$T/sum.csv' | cut -d, -f6 | sort -u)\" = 3 ]"
check "summarize --csv: none's median ratio is 1" \
    sh -c "[ \"\$(grep ',none,' '$T/sum.csv' | cut -d, -f7 | sort -u)\" = 1 ]"
check "summarize --csv: paper's full at G 0.5" \
    grep -q '^ctm,0.5,0.1,0.3,full,3,.*,80,[^,]*,[0-9]*,,$' "$T/sum.csv"
check "summarize --csv header" [ "$(head -1 "$T/sum.csv")" = \
    "plant,G_km,p_p,p_a,case,runs,median_delay_ratio,reduction_pct,median_messages,paper_reduction_pct,median_removable_ratio,removable_runs,median_fuel_ratio,median_co2_ratio" ]
median() { # the median of the numbers on stdin (empty lines ignored), or nothing
    grep -v '^$' | sort -g | awk '{ v[NR] = $1 }
        END { if (NR % 2) print v[(NR + 1) / 2]; else if (NR) print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}
near() { # near A B: both empty, or numbers within 1e-6
    awk -v a="$1" -v b="$2" 'BEGIN { d = a - b; exit !((a == "" && b == "") || (a != "" && b != "" && d < 1e-6 && d > -1e-6)) }'
}
for key in 0.5,0.1,none 0.5,0.1,full 1,0.5,adaptive 1,0.1,predefined; do
    g=${key%%,*}; rest=${key#*,}; pp=${rest%%,*}; c=${rest#*,}
    vals=$(awk -F, -v g=$g -v pp=$pp -v c=$c 'NR > 1 && $2 == g && $3 == pp && $7 == c { print $12 }' "$T/full.csv")
    want=$(echo "$vals" | median)
    n_want=$(echo "$vals" | grep -c -v '^$')
    row=$(grep "^ctm,$g,$pp,0.3,$c," "$T/sum.csv")
    got=$(echo "$row" | cut -d, -f11)
    check "median removable ratio of G $g p_p $pp $c = middle of the $n_want defined ($want)" \
        near "$want" "$got"
    check "... removable_runs = $n_want" [ "$(echo "$row" | cut -d, -f12)" = "$n_want" ]
done
check "summarize table shows the removable block" grep -q "median removable ratio" "$T/sum.txt"
"$CAVSIM" summarize --csv "$T/old.csv" > "$T/old.sum"
check "an old-format sweep file still summarizes" [ $? -eq 0 ]
check "... with the same delay-ratio columns" \
    sh -c "[ \"\$(cut -d, -f1-10 '$T/old.sum')\" = \"\$(cut -d, -f1-10 '$T/sum.csv')\" ]"
check "... and the removable medians empty, 0 runs" \
    sh -c "[ \"\$(tail -n +2 '$T/old.sum' | cut -d, -f11,12 | sort -u)\" = ',0' ]"
"$CAVSIM" summarize "$T/old.csv" > "$T/old.txt"
check "... and as a table, saying the column is missing" grep -q "no removable_ratio column" "$T/old.txt"
{ head -3 "$T/full.csv"; echo "ctm,0.5,0.1,0.3,9,1,none,1,1,abc,1,1,1,1,1,1,1,,,,,1"; } > "$T/mal.csv"
"$CAVSIM" summarize "$T/mal.csv" > /dev/null 2> "$T/mal.err"
check "a malformed sweep file exits 2" [ $? -eq 2 ]
check "... naming file:line: column" grep -q "mal.csv:4: delay_ratio" "$T/mal.err"
{ head -3 "$T/full.csv"; echo "ctm,0.5,0.1,0.3,9,1,none,1,1,1,1,x,1,1,1,1,1,,,,,1"; } > "$T/mal2.csv"
"$CAVSIM" summarize "$T/mal2.csv" > /dev/null 2> "$T/mal2.err"
rc=$?
check "a non-numeric removable_ratio exits 2 naming file:line: column" \
    sh -c "[ $rc -eq 2 ] && grep -q 'mal2.csv:4: removable_ratio' '$T/mal2.err'"

# ---- non-finite numbers are refused by every reader (summarize looped on a NaN key) ----
"$CAVSIM" sweep "$S" --runs 3 --quiet --out "$T/nf.csv" > /dev/null 2>&1
for v in nan inf -inf 1e400; do
    sed "2s/^ctm,0.5,/ctm,$v,/" "$T/nf.csv" > "$T/nf_$v.csv"
    timeout 20 "$CAVSIM" summarize "$T/nf_$v.csv" > /dev/null 2> "$T/nf.err"
    rc=$?
    check "summarize with a $v key exits 2 at once" [ $rc -eq 2 ]
    check "... one line naming file:2: G_km" \
        sh -c "[ \$(wc -l < '$T/nf.err') -eq 1 ] && grep -q 'nf_$v.csv:2: G_km: not a finite number' '$T/nf.err'"
done
cp "$T/nf.csv.meta" "$T/nf_nan.csv.meta"
cp "$T/nf_nan.csv" "$T/nf_nan.before"
"$CAVSIM" sweep "$S" --runs 3 --quiet --out "$T/nf_nan.csv" > /dev/null 2>&1
check "resuming into a file with a NaN key exits 2" [ $? -eq 2 ]
check "... and leaves it byte-identical" cmp -s "$T/nf_nan.csv" "$T/nf_nan.before"

# ---- a refused resume changes nothing, not even a torn last line ----
cp "$T/nf.csv" "$T/rt.csv"
cp "$T/nf.csv.meta" "$T/rt.csv.meta"
sed -n 2p "$T/nf.csv" >> "$T/rt.csv"            # a row seen twice: refused
printf 'ctm,0.5,0.1,0.3,2,99,fu' >> "$T/rt.csv"  # and a torn last line
cp "$T/rt.csv" "$T/rt.before"
cp "$T/rt.csv.meta" "$T/rt.meta.before"
"$CAVSIM" sweep "$S" --runs 3 --quiet --out "$T/rt.csv" > /dev/null 2>&1
check "a resume into a file with a doubled row exits 2" [ $? -eq 2 ]
check "... and leaves the file (torn line included) and its sidecar byte-identical" \
    sh -c "cmp -s '$T/rt.csv' '$T/rt.before' && cmp -s '$T/rt.csv.meta' '$T/rt.meta.before'"

# ---- CR-only line endings: a resume keeps every row and doubles none ----
tr '\n' '\r' < "$T/nf.csv" > "$T/cr.csv"
cp "$T/nf.csv.meta" "$T/cr.csv.meta"
cp "$T/cr.csv" "$T/cr.before"
"$CAVSIM" sweep "$S" --runs 3 --quiet --out "$T/cr.csv" > /dev/null 2>&1
check "resuming a complete CR-only file exits 0" [ $? -eq 0 ]
check "... and leaves it byte-identical (no row dropped or recomputed)" cmp -s "$T/cr.csv" "$T/cr.before"
"$CAVSIM" sweep "$S" --runs 4 --quiet --out "$T/cr.csv" > /dev/null 2>&1
# 4 combinations x 4 runs x 5 cases, each key once
check "... and one more run adds only its rows (80 keys, none twice)" \
    sh -c "[ \$(tr '\\r' '\\n' < '$T/cr.csv' | tail -n +2 | grep -c .) -eq 80 ] && [ \$(tr '\\r' '\\n' < '$T/cr.csv' | tail -n +2 | cut -d, -f2,3,4,5,7 | sort -u | wc -l) -eq 80 ]"

# ---- a second sweep into a file being written is refused, nothing doubled ----
"$CAVSIM" sweep "$S" --runs 500 --jobs 1 --quiet --out "$T/lk.csv" > /dev/null 2>&1 &
first=$!
i=0
while [ ! -s "$T/lk.csv.lock" ] && [ $i -lt 100 ]; do sleep 0.05; i=$((i + 1)); done
"$CAVSIM" sweep "$S" --runs 500 --jobs 1 --quiet --out "$T/lk.csv" > /dev/null 2> "$T/lk.err"
rc=$?
wait $first
check "a concurrent sweep into the same file exits 2" [ $rc -eq 2 ]
check "... naming the first sweep's pid ($first)" grep -q "in use by another cavsim (pid $first)" "$T/lk.err"
# 4 combinations x 500 runs x 5 cases, each key once (500 runs: the first sweep
# must still run when the second starts, about 5 s here)
check "... and the first sweep's file has every row once" \
    sh -c "[ \$(tail -n +2 '$T/lk.csv' | cut -d, -f2,3,4,5,7 | sort -u | wc -l) -eq 10000 ] && [ \$(wc -l < '$T/lk.csv') -eq 10001 ]"

finish CLI
