#!/usr/bin/env bats
# bad_input.bats - bad input, faults and concurrent use lose no data: every
# reader of a sweep file (summarize, resume, merge) accepts the same rows
# and refuses the rest with file:line: column: reason and exit 2, leaving
# every file byte-identical; a second sweep into a file being written is
# refused; write errors (a full device, a file-size limit) are reported with
# their reason and leave whole rows; bad scenario files are one-line errors.
# The reference is a sweep of scenarios/short.ini with 3 runs (12 jobs x 5
# cases = 60 rows; grid G 0.5,1 x p_p 0.1,0.5 x p_a 0.3).
load helper

S=scenarios/short.ini

setup_file() {
    load helper
    # one worker: rows in job order, so row 2 is (G 0.5, p_p 0.1, p_a 0.3, run 0,
    # none), which the checks below edit (with two, whichever job ends first)
    "$CAVSIM" sweep "$S" --runs 3 --jobs 1 --quiet --out "$F/s.csv"
    concurrent_sweeps
}

# copy_sweep NAME: $T/NAME.csv and its sidecar, copies of the reference.
copy_sweep() {
    cp "$F/s.csv" "$T/$1.csv"
    cp "$F/s.csv.meta" "$T/$1.csv.meta"
}

# snapshot NAME / assert_untouched NAME: the file and sidecar are byte-identical.
snapshot() {
    cp "$T/$1.csv" "$T/$1.before"
    cp "$T/$1.csv.meta" "$T/$1.meta.before"
}
assert_untouched() {
    assert_same "$T/$1.csv" "$T/$1.before"
    assert_same "$T/$1.csv.meta" "$T/$1.meta.before"
}

@test "the reference sweep has 60 rows" {
    assert_lines_count "$F/s.csv" 61
}

# ---- non-finite numbers (summarize looped on a NaN key) ----

nonfinite_summarize() { # nonfinite_summarize VALUE: summarize of the reference with a VALUE key
    sed "2s/^ctm,0.5,/ctm,$1,/" "$F/s.csv" > "$T/nf_$1.csv"
    run timeout 20 "$CAVSIM" summarize "$T/nf_$1.csv"
}

@test "summarize with a nan key exits 2 at once" {
    nonfinite_summarize nan
    assert_failure 2
}

@test "... one line naming file:2: G_km (nan)" {
    nonfinite_summarize nan
    assert_output "cavsim: $T/nf_nan.csv:2: G_km: not a finite number: 'nan'"
}

@test "summarize with an inf key exits 2 at once" {
    nonfinite_summarize inf
    assert_failure 2
}

@test "... one line naming file:2: G_km (inf)" {
    nonfinite_summarize inf
    assert_output "cavsim: $T/nf_inf.csv:2: G_km: not a finite number: 'inf'"
}

@test "summarize with a -inf key exits 2 at once" {
    nonfinite_summarize -inf
    assert_failure 2
}

@test "... one line naming file:2: G_km (-inf)" {
    nonfinite_summarize -inf
    assert_output "cavsim: $T/nf_-inf.csv:2: G_km: not a finite number: '-inf'"
}

@test "summarize with a 1e400 key exits 2 at once" {
    nonfinite_summarize 1e400
    assert_failure 2
}

@test "... one line naming file:2: G_km (1e400)" {
    nonfinite_summarize 1e400
    assert_output "cavsim: $T/nf_1e400.csv:2: G_km: not a finite number: '1e400'"
}

@test "summarize --csv with a NaN p_p exits 2 (it gave a NaN group)" {
    sed '2s/^ctm,0.5,0.1,/ctm,0.5,nan,/' "$F/s.csv" > "$T/n.csv"
    run timeout 20 "$CAVSIM" summarize --csv "$T/n.csv"
    assert_failure 2
    assert_output --partial "n.csv:2: p_p: not a finite number"
}

@test "summarize --csv with a NaN p_a exits 2" {
    sed '2s/^ctm,0.5,0.1,0.3,/ctm,0.5,0.1,NaN,/' "$F/s.csv" > "$T/n.csv"
    run timeout 20 "$CAVSIM" summarize --csv "$T/n.csv"
    assert_failure 2
    assert_output --partial "n.csv:2: p_a: not a finite number"
}

resume_nan() { # a resume into the reference with a NaN key
    copy_sweep nf
    sed -i '2s/^ctm,0.5,/ctm,nan,/' "$T/nf.csv"
    snapshot nf
    run "$CAVSIM" sweep "$S" --runs 3 --quiet --out "$T/nf.csv"
}

@test "resuming into a file with a NaN key exits 2" {
    resume_nan
    assert_failure 2
}

@test "... and leaves it byte-identical" {
    resume_nan
    assert_untouched nf
}

@test "resuming into a file with an inf key exits 2 (inf matched the first grid value)" {
    copy_sweep nf
    sed -i '2s/^ctm,0.5,/ctm,inf,/' "$T/nf.csv"
    snapshot nf
    run "$CAVSIM" sweep "$S" --runs 3 --quiet --out "$T/nf.csv"
    assert_failure 2
    assert_output --partial "nf.csv:2: G_km: not a finite number"
    assert_untouched nf
}

@test "summarize /dev/zero exits 2 at once (it allocated until out of memory)" {
    run timeout 20 "$CAVSIM" summarize /dev/zero
    assert_failure 2
    assert_output "cavsim: /dev/zero: refused: a device, not a regular file"
}

@test "summarize of a FIFO exits 2 at once (it waited for a writer)" {
    mkfifo "$T/fifo.csv"
    run timeout 20 "$CAVSIM" summarize "$T/fifo.csv"
    assert_failure 2
    assert_output "cavsim: $T/fifo.csv: refused: a FIFO, not a regular file"
}

@test "run /dev/zero exits 2 at once (it hung)" {
    run timeout 20 "$CAVSIM" run /dev/zero --out "$T/z"
    assert_failure 2
    assert_output "cavsim: /dev/zero: refused: a device, not a regular file"
}

# ---- a refused resume changes nothing, not even a torn last line ----

@test "a resume into a file with a doubled row exits 2" {
    copy_sweep rt
    sed -n 2p "$F/s.csv" >> "$T/rt.csv"           # a row seen twice: refused
    printf 'ctm,0.5,0.1,0.3,2,99,fu' >> "$T/rt.csv" # and a torn last line
    snapshot rt
    run "$CAVSIM" sweep "$S" --runs 3 --quiet --out "$T/rt.csv"
    assert_failure 2
    assert_output --partial "rt.csv:62: row (G 0.5, p_p 0.1, p_a 0.3, run 0, none) appears twice"
}

@test "... and leaves the file (torn line included) and its sidecar byte-identical" {
    copy_sweep rt
    sed -n 2p "$F/s.csv" >> "$T/rt.csv"
    printf 'ctm,0.5,0.1,0.3,2,99,fu' >> "$T/rt.csv"
    snapshot rt
    "$CAVSIM" sweep "$S" --runs 3 --quiet --out "$T/rt.csv" 2> /dev/null || true
    assert_untouched rt
}

# ---- CR-only line endings: a resume keeps every row and doubles none ----

@test "resuming a complete CR-only file exits 0" {
    tr '\n' '\r' < "$F/s.csv" > "$T/cr.csv"
    cp "$F/s.csv.meta" "$T/cr.csv.meta"
    run "$CAVSIM" sweep "$S" --runs 3 --quiet --out "$T/cr.csv"
    assert_success
}

@test "... and leaves it byte-identical (no row dropped or recomputed)" {
    tr '\n' '\r' < "$F/s.csv" > "$T/cr.csv"
    cp "$T/cr.csv" "$T/cr.before"
    cp "$F/s.csv.meta" "$T/cr.csv.meta"
    "$CAVSIM" sweep "$S" --runs 3 --quiet --out "$T/cr.csv"
    assert_same "$T/cr.csv" "$T/cr.before"
}

@test "... and one more run adds only its rows (80 keys, none twice)" {
    tr '\n' '\r' < "$F/s.csv" > "$T/cr.csv"
    cp "$F/s.csv.meta" "$T/cr.csv.meta"
    "$CAVSIM" sweep "$S" --runs 4 --quiet --out "$T/cr.csv"
    # 4 combinations x 4 runs x 5 cases, each key once
    run sh -c "tr '\\r' '\\n' < '$T/cr.csv' | tail -n +2 | grep -c ."
    assert_output 80
    run sh -c "tr '\\r' '\\n' < '$T/cr.csv' | tail -n +2 | cut -d, -f2,3,4,5,7 | sort -u | wc -l"
    assert_output 80
}

# ---- a stray quote swallowed rows (summarize counted 9 of 60, resumes re-appended) ----

@test "summarize of a file with a stray quote exits 2 naming file:11: plant" {
    copy_sweep q
    sed -i '11s/^ctm,/"ctm,/' "$T/q.csv"
    snapshot q
    run "$CAVSIM" summarize "$T/q.csv"
    assert_failure 2
    assert_output --regexp "^cavsim: $T/q.csv:11: plant: unbalanced quote"
    assert_untouched q
}

@test "a resume into a file with a stray quote exits 2 and leaves it byte-identical" {
    copy_sweep q
    sed -i '11s/^ctm,/"ctm,/' "$T/q.csv"
    snapshot q
    run "$CAVSIM" sweep "$S" --runs 3 --quiet --out "$T/q.csv"
    assert_failure 2
    assert_output --regexp "q.csv:11: plant: unbalanced quote"
    assert_untouched q
}

@test "a merge of a file with a stray quote exits 2 and writes nothing" {
    copy_sweep q
    sed -i '11s/^ctm,/"ctm,/' "$T/q.csv"
    run "$CAVSIM" merge "$T/out.csv" "$T/q.csv"
    assert_failure 2
    assert_output --regexp "q.csv:11: plant: unbalanced quote"
    [ ! -e "$T/out.csv" ]
}

@test "a stray quote on a CRLF file is found on the same line" {
    sed 's/$/\r/; 11s/^ctm,/"ctm,/' "$F/s.csv" > "$T/q.csv"
    run "$CAVSIM" summarize "$T/q.csv"
    assert_failure 2
    assert_output --regexp "q.csv:11: plant: unbalanced quote"
}

# ---- one reader contract: summarize, resume and merge refuse the same rows ----

# refused_by_all SED-EXPR LINE COLUMN: the reference with the edit is
# refused by summarize, resume and merge, each naming file:LINE: COLUMN and
# exiting 2; the file stays byte-identical and merge writes nothing.
refused_by_all() {
    copy_sweep b
    sed -i "$1" "$T/b.csv"
    snapshot b
    local want="b.csv:$2: $3: "
    run "$CAVSIM" summarize "$T/b.csv"
    assert_failure 2
    assert_output --partial "$want"
    run "$CAVSIM" sweep "$S" --runs 3 --quiet --out "$T/b.csv"
    assert_failure 2
    assert_output --partial "$want"
    assert_untouched b
    run "$CAVSIM" merge "$T/m.csv" "$T/b.csv"
    assert_failure 2
    assert_output --partial "$want"
    [ ! -e "$T/m.csv" ]
}

@test "an unknown case is refused by all three readers" {
    refused_by_all '5s/,none,/,nonee,/; 5s/,predefined,/,nonee,/; 5s/,adaptive,/,nonee,/; 5s/,all,/,nonee,/; 5s/,full,/,nonee,/' 5 case
}

@test "an empty case is refused by all three readers" {
    refused_by_all '7s/^\(\([^,]*,\)\{6\}\)[^,]*,/\1,/' 7 case
}

@test "an empty plant is refused by all three readers" {
    refused_by_all '3s/^ctm,/,/' 3 plant
}

@test "an unknown plant is refused by all three readers" {
    refused_by_all '3s/^ctm,/ctmx,/' 3 plant
}

@test "a garbage tts_veh_h is refused by all three readers" {
    refused_by_all '9s/^\(\([^,]*,\)\{7\}\)[^,]*,/\1x1,/' 9 tts_veh_h
}

@test "a hexadecimal messages count is refused by all three readers" {
    refused_by_all '9s/^\(\([^,]*,\)\{12\}\)[^,]*,/\10x10,/' 9 messages
}

@test "a G off the sweep's grid is refused by all three readers" {
    refused_by_all '4s/^ctm,0.5,/ctm,0.75,/' 4 G_km
}

@test "a 1e400 key is refused by all three readers" {
    refused_by_all '4s/^ctm,0.5,/ctm,1e400,/' 4 G_km
}

@test "a run that is not a whole number is refused by all three readers" {
    refused_by_all '6s/^\(\([^,]*,\)\{4\}\)[^,]*,/\11.5,/' 6 run
}

@test "a seed that is not a whole number is refused by all three readers" {
    refused_by_all '6s/^\(\([^,]*,\)\{5\}\)[^,]*,/\1-3,/' 6 seed
}

# ---- merge compares keys as numbers and checks every sidecar ----

@test "merge: 0.5 and 0.50 are one key (refused as a row in two inputs)" {
    copy_sweep a
    sed '2s/^ctm,0.5,/ctm,0.50,/' "$F/s.csv" > "$T/b.csv"
    cp "$F/s.csv.meta" "$T/b.csv.meta"
    run "$CAVSIM" merge "$T/m.csv" "$T/a.csv" "$T/b.csv"
    assert_failure 2
    assert_output "cavsim: $T/b.csv:2: row (G 0.50, p_p 0.1, p_a 0.3, run 0, none) is already in an earlier input"
    [ ! -e "$T/m.csv" ]
}

@test "merge: 0.5 and 0.50 within one input are refused too" {
    copy_sweep a
    sed -n 2p "$F/s.csv" | sed 's/^ctm,0.5,/ctm,0.50,/' >> "$T/a.csv"
    run "$CAVSIM" merge "$T/m.csv" "$T/a.csv"
    assert_failure 2
    assert_output --partial "a.csv:62: row (G 0.50, p_p 0.1, p_a 0.3, run 0, none) appears twice"
}

@test "merge checks a single input's sidecar (a seed that is no number)" {
    copy_sweep a
    sed -i 's/^seed=.*/seed=abc/' "$T/a.csv.meta"
    run "$CAVSIM" merge "$T/m.csv" "$T/a.csv"
    assert_failure 2
    assert_output "cavsim: $T/a.csv.meta: seed: not a valid sweep sidecar value: 'abc'"
    [ ! -e "$T/m.csv" ] && [ ! -e "$T/m.csv.meta" ]
}

@test "merge checks every input's sidecar (a grid list that is no list)" {
    copy_sweep a
    copy_sweep b
    sed -i 's/^p_actuator=.*/p_actuator=0.3,,x/' "$T/b.csv.meta"
    run "$CAVSIM" merge "$T/m.csv" "$T/a.csv" "$T/b.csv"
    assert_failure 2
    assert_output --partial "b.csv.meta: p_actuator: not a valid sweep sidecar value"
}

@test "a merge of the 3 shards of the reference resumes as complete, byte-identical" {
    for k in 1 2 3; do
        "$CAVSIM" sweep "$S" --runs 3 --jobs 1 --quiet --shard $k/3 --out "$T/p$k.csv"
    done
    run "$CAVSIM" merge "$T/m.csv" "$T/p1.csv" "$T/p2.csv" "$T/p3.csv"
    assert_success
    cp "$T/m.csv" "$T/m.before"
    run "$CAVSIM" sweep "$S" --runs 3 --quiet --out "$T/m.csv"
    assert_success
    assert_same "$T/m.csv" "$T/m.before"
    assert_lines_count "$T/m.csv" 61
}

# ---- a second sweep into a file being written is refused, nothing doubled ----

# A sweep of 4 combinations x 1000 runs (several seconds, so the first is
# still running) and a second one into the same file once the first holds
# the lock, made once by setup_file for the three tests below (each made
# them anew before): the first's pid in $F/lk.pid, whether it still ran
# when the second was refused in $F/lk.alive (kill -0's status), its own
# exit status in $F/lk.rc, the second's status and message in
# $F/second.{rc,err}.
concurrent_sweeps() {
    "$CAVSIM" sweep "$S" --runs 1000 --jobs 1 --quiet --out "$F/lk.csv" > /dev/null 2>&1 &
    local first=$! i=0 rc=0
    echo $first > "$F/lk.pid"
    while [ ! -s "$F/lk.csv.lock" ] && [ $i -lt 200 ]; do sleep 0.05; i=$((i + 1)); done
    "$CAVSIM" sweep "$S" --runs 1000 --jobs 1 --quiet --out "$F/lk.csv" > /dev/null \
        2> "$F/second.err" || rc=$?
    echo $rc > "$F/second.rc"
    rc=0
    kill -0 $first || rc=$?
    echo $rc > "$F/lk.alive"
    rc=0
    wait $first || rc=$?
    echo $rc > "$F/lk.rc"
}

# assert_first_ran: the first sweep was still running when the second was
# refused, and it ended well.
assert_first_ran() {
    [ "$(cat "$F/lk.alive")" = 0 ] || fail "the first sweep was over when the second was refused"
    [ "$(cat "$F/lk.rc")" = 0 ] || fail "the first sweep exited $(cat "$F/lk.rc")"
}

@test "a concurrent sweep into the same file exits 2" {
    assert_first_ran
    run cat "$F/second.rc"
    assert_output 2
}

@test "... naming the first sweep's pid" {
    assert_first_ran
    run cat "$F/second.err"
    assert_output "cavsim: $F/lk.csv: in use by another cavsim (pid $(cat "$F/lk.pid")): a sweep or merge into it is running"
}

@test "... and the first sweep's file has every row once" {
    assert_first_ran
    # 4 combinations x 1000 runs x 5 cases, each key once
    run sh -c "tail -n +2 '$F/lk.csv' | cut -d, -f2,3,4,5,7 | sort -u | wc -l"
    assert_output 20000
    assert_lines_count "$F/lk.csv" 20001
}

@test "a merge into a file a sweep is writing is refused" {
    "$CAVSIM" sweep "$S" --runs 1000 --jobs 1 --quiet --out "$T/lk.csv" > /dev/null 2>&1 &
    first=$!
    i=0
    # the lock and the file the sweep creates under it (else the rm may come first)
    while { [ ! -s "$T/lk.csv.lock" ] || [ ! -e "$T/lk.csv" ]; } && [ $i -lt 200 ]; do
        sleep 0.05
        i=$((i + 1))
    done
    rm -f "$T/lk.csv" # the merge must not create it under the running sweep
    copy_sweep a
    run "$CAVSIM" merge "$T/lk.csv" "$T/a.csv"
    kill $first
    wait $first || true
    assert_failure 2
    assert_output --partial "in use by another cavsim (pid $first)"
}

# ---- write errors: a full device, a file-size limit ----

@test "run --keys > /dev/full exits 1 naming the reason" {
    run sh -c "'$CAVSIM' run --keys > /dev/full"
    assert_failure 1
    assert_output "cavsim: stdout: write failed: No space left on device"
}

# Outputs of several lengths, each longer than stdio's buffer (4 KiB on
# /dev/full): the first write that fails is an implicit flush in the middle,
# after which stdio has dropped the buffer and the final flush has nothing
# to write; the reason must still be the first failed write's.  (--keys
# with the hold plug-in, 16.7 kB, said "error on the stream" when only the
# final flush kept errno.)  Summarize of a 280-row sweep prints ~43 kB.
@test "outputs far longer than stdio's buffer > /dev/full: the reason, whatever the length" {
    local hold=${BUILD:-build}/tests/plugins/hold.so c p out rc
    for c in "run --keys" "compare --keys" "run --help" "sweep --help" "summarize --help"; do
        for p in "" "--plugin $hold"; do
            rc=0
            out=$(sh -c "'$CAVSIM' $p $c > /dev/full" 2>&1) || rc=$?
            [ "$rc" = 1 ] && [ "$out" = "cavsim: stdout: write failed: No space left on device" ] ||
                fail "$p $c: exit $rc: $out"
        done
    done
    # 20 G x 7 p_p x 1 run x 2 cases: 280 rows
    "$CAVSIM" sweep "$S" --runs 1 --set sweep.gap_km=0.5,0.6,0.7,0.8,0.9,1,1.1,1.2,1.3,1.4,1.5,1.6,1.7,1.8,1.9,2,2.1,2.2,2.3,2.4 \
        --set sweep.p_probe=0.1,0.2,0.3,0.4,0.5,0.6,0.7 --set cases=none,full --jobs 1 --quiet \
        --out "$T/big.csv"
    [ "$("$CAVSIM" summarize "$T/big.csv" | wc -c)" -gt 40000 ]
    run sh -c "'$CAVSIM' summarize '$T/big.csv' > /dev/full"
    assert_failure 1
    assert_output "cavsim: stdout: write failed: No space left on device"
}

@test "summarize > /dev/full exits 1 naming the reason" {
    run sh -c "'$CAVSIM' summarize '$F/s.csv' > /dev/full"
    assert_failure 1
    assert_output --partial "No space left on device"
}

@test "--version > /dev/full exits 1" {
    run sh -c "'$CAVSIM' --version > /dev/full"
    assert_failure 1
}

# Per-step tables of a run under a file-size limit of 64 KiB: the run fails.
limited_run() {
    (ulimit -f 64 && exec "$CAVSIM" run "$S" --seed 2 --case adaptive --out "$T/r") \
        > "$T/r.out" 2> "$T/r.err"
}

@test "a run under a file-size limit exits 1 with one line naming the table and the reason" {
    run limited_run
    assert_failure 1
    assert_one_line "$T/r.err" '^cavsim: .*/r/[a-z]+\.csv: write failed: File too large$'
}

@test "... every per-step table keeps whole rows with their header" {
    limited_run || true
    for f in density estimate cavs waves; do
        p="$T/r/$f.csv"
        [ "$(wc -c < "$p")" -le 65536 ]
        [ -s "$p" ] || continue # a table that got nothing at all is empty
        [ "$(last_byte "$p")" = '\n' ] || fail "$f.csv ends mid-row"
        n=$(head -1 "$p" | awk -F, '{ print NF }')
        run awk -F, -v n="$n" 'NF != n { bad++ } END { print bad + 0 }' "$p"
        assert_output 0
    done
    head -1 "$T/r/waves.csv" | grep -qx "t_s,wave,tail_cell,head_cell,head_km,rho_c,source"
}

@test "... and an old run in the directory is left as it was (two runs never mix)" {
    "$CAVSIM" run "$S" --seed 2 --out "$T/r" > /dev/null
    [ -s "$T/r/summary.csv" ]
    cp "$T/r/summary.csv" "$T/summary.before"
    limited_run || true
    cmp "$T/r/summary.csv" "$T/summary.before"
}

@test "a sweep under a file-size limit exits 1 naming the reason, keeping whole jobs" {
    copy_sweep f
    limit=$(( ($(wc -c < "$T/f.csv") + 3000) / 1024 )) # room for a few more jobs only
    run sh -c "ulimit -f $limit && exec '$CAVSIM' sweep '$S' --runs 6 --jobs 1 --quiet --out '$T/f.csv'"
    assert_failure 1
    assert_output --partial "f.csv: write failed: File too large"
    [ "$(last_byte "$T/f.csv")" = '\n' ]
    rows=$(($(wc -l < "$T/f.csv") - 1))
    [ $((rows % 5)) -eq 0 ] && [ "$rows" -gt 60 ] && [ "$rows" -lt 120 ]
    # and the same command without the limit completes it, no row doubled
    run "$CAVSIM" sweep "$S" --runs 6 --jobs 1 --quiet --out "$T/f.csv"
    assert_success
    run sh -c "tail -n +2 '$T/f.csv' | cut -d, -f2,3,4,5,7 | sort -u | wc -l"
    assert_output 120
    assert_lines_count "$T/f.csv" 121
}

# ---- scenario files ----

@test "the CFL check covers W: paper.ini with w_kmh=150 exits 2 naming step_s, W and w_kmh's --set" {
    run "$CAVSIM" run scenarios/paper.ini --set w_kmh=150 --set wave_rho_c_min=119 \
        --set waves_min=3 --seed 1 --out "$T/w"
    assert_failure 2
    assert_output --regexp '^cavsim: --set: step_s: T\*W = 3.6 s \* 150 km/h = 0.15 km exceeds cell length L = 0.1 km .*w_kmh: --set'
    [ ! -e "$T/w/density.csv" ]
}

@test "params.ini of many overrides and a 32-value sweep list loads again and redoes the run" {
    list=$(awk 'BEGIN { for (i = 0; i < 32; i++) printf "%s%.15g", i ? "," : "", 0.1 + i * 0.0123456789012345 }')
    run "$CAVSIM" run "$S" --set sweep.gap_km="$list" --set sigma=39.123456789 \
        --set alpha=0.2512345 --set delta_km=0.512345678 --set q0_vehh=3100.12345 \
        --set inflow_block_s=300.5 --set rho0_spread=0.15 --set wave_spill_min_s=10.25 \
        --set wave_spill_max_s=50.75 --set sweep.p_probe=0.1,0.2,0.3,0.4,0.5,0.6 --seed 7 \
        --case adaptive --out "$T/pi"
    assert_success
    run awk 'length($0) > 198' "$T/pi/params.ini"
    assert_output ""
    [ "$(grep -c '^;' "$T/pi/params.ini")" -gt 0 ]
    run "$CAVSIM" run "$T/pi/params.ini" --out "$T/pi2"
    assert_success
    for f in density estimate cavs waves; do assert_same "$T/pi/$f.csv" "$T/pi2/$f.csv"; done
    # and the sweep list came back whole: 32 x 6 x 1 combinations
    run "$CAVSIM" sweep "$T/pi/params.ini" --runs 1 --shard 1/1000000 --quiet --out "$T/pi.csv"
    assert_success
    run grep -c '^gap_km=' "$T/pi.csv.meta"
    assert_output 1
    run sh -c "grep '^gap_km=' '$T/pi.csv.meta' | tr ',' '\\n' | wc -l"
    assert_output 32
}

@test "a NUL at the start of a line is an error naming the line (it dropped the line)" {
    printf '[fd]\n\0sigma = 130\n' > "$T/nul.ini"
    run "$CAVSIM" run "$T/nul.ini" --out "$T/x"
    assert_failure 2
    assert_output "cavsim: $T/nul.ini:2: a NUL byte: not a text file"
}

@test "a file of NULs is an error (it was the paper's defaults)" {
    head -c 4096 /dev/zero > "$T/zeros.ini"
    run "$CAVSIM" run "$T/zeros.ini" --out "$T/x"
    assert_failure 2
    assert_output "cavsim: $T/zeros.ini:1: a NUL byte: not a text file"
}

@test "a NUL mid-line is an error naming the line (it read as 'line too long')" {
    printf '[fd]\nsigma = 3\0000\n' > "$T/nul2.ini"
    run "$CAVSIM" run "$T/nul2.ini" --out "$T/x"
    assert_failure 2
    assert_output "cavsim: $T/nul2.ini:2: a NUL byte: not a text file"
}

@test "an over-long line is an error naming the line" {
    { printf '[fd]\n; '; head -c 300 /dev/zero | tr '\0' x; printf '\nsigma = 35\n'; } > "$T/long.ini"
    run "$CAVSIM" run "$T/long.ini" --out "$T/x"
    assert_failure 2
    assert_output "cavsim: $T/long.ini:2: line longer than 198 characters"
}

@test "control characters are not text, and are escaped in the message" {
    printf '[fd]\nsigma = \033[2J40\n' > "$T/esc.ini"
    run "$CAVSIM" run "$T/esc.ini" --out "$T/x"
    assert_failure 2
    assert_output "cavsim: $T/esc.ini:2: control character 0x1b: not a text file"
}

@test "a --set value with an escape sequence is echoed escaped" {
    run "$CAVSIM" run "$S" --set "$(printf 'sigma=\033[2J')" --out "$T/x"
    assert_failure 2
    assert_output "cavsim: --set: sigma: not a number: '\\x1b[2J'"
}

@test "hexadecimal is refused for a decimal key" {
    printf '[fd]\nsigma = 0x10\n' > "$T/hex.ini"
    run "$CAVSIM" run "$T/hex.ini" --out "$T/x"
    assert_failure 2
    assert_output "cavsim: $T/hex.ini:2: sigma: not a number: '0x10'"
}

@test "hexadecimal is refused for an integer key" {
    printf '[waves]\nwaves_min = 0x1\n' > "$T/hexi.ini"
    run "$CAVSIM" run "$T/hexi.ini" --out "$T/x"
    assert_failure 2
    assert_output "cavsim: $T/hexi.ini:2: waves_min: not an integer: '0x1'"
}

@test "text after a section header is refused" {
    printf '[fd] junk\nsigma = 35\n' > "$T/junk.ini"
    run "$CAVSIM" run "$T/junk.ini" --out "$T/x"
    assert_failure 2
    assert_output "cavsim: $T/junk.ini:1: text after the section header"
}

@test "p_jam = 90: the error names p_jam's line and every key involved with its origin" {
    printf '[fd]\np_jam = 90\n' > "$T/pj.ini"
    run "$CAVSIM" run "$T/pj.ini" --out "$T/x"
    assert_failure 2
    assert_output "cavsim: $T/pj.ini:2: wave_rho_c_min: wave_rho_c_min (100) must be in (sigma = 40, p_jam = 90] (set: wave_rho_c_min: default, sigma: default, p_jam: $T/pj.ini:2)"
}
