#!/usr/bin/env bats
# batch_faults.bats - sweeps and merges in shared directories and under
# faults (issue 23, findings 2, 3, 4, 5, 7, 8, 9):
#  - no file a sweep or merge creates or truncates (FILE, FILE.lock,
#    FILE.meta and their temporaries, a merge's output) is opened through a
#    symlink or as a FIFO: refused with one line naming it, the link's target
#    byte-identical (a dangling one not created), never a hang;
#  - a worker that dies (SIGKILL) while its sumo runs: the parent exits with
#    one line and releases the lock, and sumo inherited no pipe of the pool;
#  - a merge killed mid-write leaves nothing (or the whole result), a second
#    merge and a resubmitted merge.sbatch finish;
#  - summarize refuses a file whose last row is cut short, naming the line
#    and the repair, or the running sweep that writes it;
#  - the delay ratio is empty where case none's delay is under 1 veh h, and
#    summarize counts the rows that have one;
#  - merge refuses shards of different --runs; a refused sweep or merge
#    creates no FILE.lock or FILE.meta, nor does a sweep whose plant will
#    not open at its first job; an empty output name writes nothing.
load helper

S=scenarios/short.ini

# a small sweep into $1 (2 runs x 4 combinations x 5 cases, one worker)
small_sweep() {
    "$CAVSIM" sweep "$S" --runs 2 --jobs 1 --quiet --out "$1"
}

# ---- symlinks and FIFOs in place of the files a sweep writes ----

@test "a symlink as FILE.lock: refused naming the lock, its target unchanged" {
    echo precious > "$T/precious"
    cp "$T/precious" "$T/precious.before"
    ln -s "$T/precious" "$T/o.csv.lock"
    run "$CAVSIM" sweep "$S" --runs 2 --jobs 1 --out "$T/o.csv"
    assert_failure
    assert_output "cavsim: $T/o.csv.lock: refused: a symlink (cavsim never writes through one)"
    assert_same "$T/precious" "$T/precious.before"
    [ ! -e "$T/o.csv" ] && [ ! -e "$T/o.csv.meta" ]
}

@test "a dangling symlink as FILE.lock, FILE.meta or FILE: its target is not created" {
    for f in o.csv.lock o.csv.meta o.csv; do
        rm -f "$T"/o.csv*
        ln -s "$T/target" "$T/$f"
        run "$CAVSIM" sweep "$S" --runs 2 --jobs 1 --quiet --out "$T/o.csv"
        assert_failure
        assert_output "cavsim: $T/$f: refused: a symlink (cavsim never writes through one)"
        [ ! -e "$T/target" ] || fail "$f: the link's target was created"
    done
}

@test "a symlink as the sidecar's temporary (FILE.meta.tmp) is never written through" {
    echo precious > "$T/precious"
    cp "$T/precious" "$T/precious.before"
    ln -s "$T/precious" "$T/o.csv.meta.tmp"
    small_sweep "$T/o.csv"
    assert_same "$T/precious" "$T/precious.before"
    [ -L "$T/o.csv.meta.tmp" ] && [ ! -L "$T/o.csv.meta" ]
}

@test "a FIFO as FILE, FILE.meta or FILE.lock: refused at once, not waited on" {
    small_sweep "$T/ref.csv"
    for f in o.csv o.csv.meta o.csv.lock; do
        rm -f "$T"/o.csv*
        cp "$T/ref.csv.meta" "$T/o.csv.meta" # a resume would read FILE
        rm -f "$T/$f"
        mkfifo "$T/$f"
        run timeout 20 "$CAVSIM" sweep "$S" --runs 2 --jobs 1 --quiet --out "$T/o.csv"
        assert_failure 1
        assert_output "cavsim: $T/$f: refused: a FIFO, not a regular file"
        [ -p "$T/$f" ] || fail "$f is no longer the FIFO"
    done
}

@test "merge into a dangling symlink does not create its target" {
    small_sweep "$T/a.csv"
    ln -s "$T/target" "$T/m.csv"
    run "$CAVSIM" merge "$T/m.csv" "$T/a.csv"
    assert_failure
    assert_output "cavsim: $T/m.csv: refused: a symlink (cavsim never writes through one)"
    [ ! -e "$T/target" ]
}

@test "merge with a symlink as OUT.lock or OUT.meta: refused, the target unchanged" {
    small_sweep "$T/a.csv"
    echo precious > "$T/precious"
    cp "$T/precious" "$T/precious.before"
    for f in m.csv.lock m.csv.meta; do
        rm -f "$T"/m.csv*
        ln -s "$T/precious" "$T/$f"
        run timeout 20 "$CAVSIM" merge "$T/m.csv" "$T/a.csv"
        assert_failure
        assert_output "cavsim: $T/$f: refused: a symlink (cavsim never writes through one)"
        assert_same "$T/precious" "$T/precious.before"
        [ ! -e "$T/m.csv" ]
    done
}

# ---- a worker dies while its sumo runs ----

# A "sumo" that records its open descriptors and its pid, then sleeps (so
# the worker waits for it to listen); the test kills the worker meanwhile.
fake_sumo() {
    cat > "$T/sumo" << EOF
#!/bin/sh
ls -l /proc/\$\$/fd > "$T/sumo.fds" 2>&1
echo \$\$ > "$T/sumo.pid"
exec sleep 60
EOF
    chmod +x "$T/sumo"
}

killed_worker() {
    fake_sumo
    # the pipes this shell has (bats's own): inherited by anything it starts
    ls -l /proc/$BASHPID/fd | grep -o 'pipe:\[[0-9]*\]' | sort -u > "$T/shell.pipes" || true
    timeout 40 "$CAVSIM" sweep "$S" --plant sumo --sumo-backend traci --sumo-binary "$T/sumo" \
        --set road_km=5 --runs 1 --jobs 1 --set sweep.gap_km=0.5 --set sweep.p_probe=0.1 \
        --set sweep.cases=none --quiet --out "$T/w.csv" > "$T/w.out" 2> "$T/w.err" &
    local pid=$! i=0
    while [ ! -s "$T/sumo.pid" ] && [ $i -lt 300 ]; do sleep 0.05; i=$((i + 1)); done
    [ -s "$T/sumo.pid" ] || fail "the fake sumo did not start: $(cat "$T/w.err")"
    sleep 0.2
    # the worker is sumo's parent
    worker=$(ps -o ppid= -p "$(cat "$T/sumo.pid")" | tr -d ' ')
    kill -9 "$worker"
    rc=0
    wait "$pid" || rc=$?
    kill "$(cat "$T/sumo.pid")" 2> /dev/null || true
}

@test "a worker killed while its sumo starts: the sweep exits at once, one line" {
    killed_worker
    [ "$rc" -ne 124 ] || fail "the sweep hung after its worker died (timeout)"
    [ "$rc" -ne 0 ]
    assert_one_line "$T/w.err" "^cavsim: sweep worker 1 died of signal 9$"
}

@test "... and released its lock (a second sweep into the file may start)" {
    killed_worker
    run "$PYTHON" -c 'import fcntl, sys; f = open(sys.argv[1], "a"); fcntl.lockf(f, fcntl.LOCK_EX | fcntl.LOCK_NB)' "$T/w.csv.lock"
    assert_success
}

@test "sumo inherits no pipe of the worker pool (close-on-exec)" {
    killed_worker
    grep -q 'sumo' "$T/sumo.fds" # the listing was made
    run sh -c "grep -o 'pipe:\[[0-9]*\]' '$T/sumo.fds' | sort -u | comm -23 - '$T/shell.pipes'"
    assert_output ""
}

# ---- a merge killed mid-write ----

# $F/big.csv: 100 000 rows of one grid point (a real row, its run renumbered)
# with a sidecar of runs=100000, so that writing the merge takes a while;
# $F/whole.csv, its merge uninterrupted.  Made once, by setup_file, for the
# three tests of a killed merge (which only read them).
big_input() {
    "$CAVSIM" sweep "$S" --runs 1 --jobs 1 --quiet --set sweep.gap_km=0.5 \
        --set sweep.p_probe=0.1 --set sweep.cases=none --out "$F/one.csv"
    {
        head -n 1 "$F/one.csv"
        tail -n 1 "$F/one.csv" | awk -F, 'BEGIN { OFS = "," } { for (i = 0; i < 100000; i++) { $5 = i; print } }'
    } > "$F/big.csv"
    sed 's/^runs=.*/runs=100000/' "$F/one.csv.meta" > "$F/big.csv.meta"
    "$CAVSIM" merge "$F/whole.csv" "$F/big.csv"
}

setup_file() {
    big_input
}

# killed_merge SIG: merge big.csv into m.csv; as soon as its output (m.csv,
# or its temporary) has bytes in it, stop the merge (SIGSTOP: the window
# held open), check it is mid-write (fewer bytes than the whole), send SIG
# and let it go on (SIGCONT) to die of it; a try that comes too late is
# made again, up to five times.
killed_merge() {
    local attempt pid f size whole
    whole=$(stat -c %s "$F/whole.csv")
    # A fast machine can finish the merge before the SIGSTOP lands; such a
    # try caught nothing, so its output goes and the merge is run again.
    for attempt in 1 2 3 4 5; do
        rm -f "$T/m.csv" "$T/m.csv.meta" "$T/m.csv.lock" "$T"/m.csv.tmp.*
        "$CAVSIM" merge "$T/m.csv" "$F/big.csv" 2> "$T/km.err" &
        pid=$!
        seen=""
        while [ -z "$seen" ] && kill -0 $pid 2> /dev/null; do
            for f in "$T"/m.csv.tmp.* "$T/m.csv"; do
                if [ -s "$f" ]; then seen=$f; break; fi
            done
        done
        kill -STOP $pid 2> /dev/null || true
        size=$( [ -n "$seen" ] && stat -c %s "$seen" 2> /dev/null || echo "$whole")
        if kill -0 $pid 2> /dev/null && [ "$size" -lt "$whole" ]; then
            kill -"$1" $pid
            # SIGKILL ends even a stopped process, and the shell may have
            # reaped it already: then there is nothing left to continue
            kill -CONT $pid 2> /dev/null || true
            wait $pid || true
            return 0
        fi
        kill -CONT $pid 2> /dev/null || true
        wait $pid || true
    done
    fail "the merge was not caught mid-write in 5 tries"
}

@test "SIGTERM mid-merge: no OUT (nothing or the whole), no temporary left" {
    killed_merge TERM
    if [ -e "$T/m.csv" ]; then assert_same "$T/m.csv" "$F/whole.csv"; fi
    run find "$T" -maxdepth 1 -name 'm.csv.tmp.*'
    assert_output ""
}

@test "SIGKILL mid-merge: no partial OUT; the merge again equals an uninterrupted one" {
    killed_merge KILL
    if [ -e "$T/m.csv" ]; then assert_same "$T/m.csv" "$F/whole.csv"; fi
    rm -f "$T/m.csv" "$T/m.csv.meta"
    "$CAVSIM" merge "$T/m.csv" "$F/big.csv"
    assert_same "$T/m.csv" "$F/whole.csv"
    grep -v '^command=' "$T/m.csv.meta" > "$T/a.meta"
    grep -v '^command=' "$F/whole.csv.meta" > "$T/b.meta"
    assert_same "$T/a.meta" "$T/b.meta"
}

@test "SIGKILL mid-merge, then the merge again as is (its sidecar left): it works" {
    killed_merge KILL
    run "$CAVSIM" merge "$T/m.csv" "$F/big.csv"
    assert_success
    assert_same "$T/m.csv" "$F/whole.csv"
}

@test "merge.sbatch resubmitted after it finished: finishes again (exit 0)" {
    mkdir "$T/o"
    for k in 1 2; do
        "$CAVSIM" sweep "$S" --runs 2 --shard $k/2 --jobs 1 --quiet --out "$T/o/part$k.csv"
    done
    CAVSIM=$CAVSIM sh cluster/slurm/merge.sbatch "$S" "$T/o" 2 --runs 2 2> "$T/first.err"
    cp "$T/o/all.csv" "$T/all.first"
    run env CAVSIM="$CAVSIM" sh cluster/slurm/merge.sbatch "$S" "$T/o" 2 --runs 2
    assert_success
    assert_same "$T/o/all.csv" "$T/all.first"
}

# ---- summarize and a torn last row ----

@test "summarize of a file cut short mid-row: exit 2, one line naming file, line and repair" {
    small_sweep "$T/t.csv"
    n=$(wc -l < "$T/t.csv")
    head -c -60 "$T/t.csv" > "$T/cut" && cat "$T/cut" > "$T/t.csv"
    run "$CAVSIM" summarize "$T/t.csv"
    assert_failure 2
    assert_output "cavsim: $T/t.csv:$n: the last row is cut short (a sweep killed while writing it): resume the sweep with the same command, or \`cavsim sweep --fill-in\` after a merge, to repair it"
}

@test "summarize --csv of a torn file is refused too, and resuming repairs it" {
    small_sweep "$T/t.csv"
    cp "$T/t.csv" "$T/whole.csv"
    head -c -60 "$T/whole.csv" > "$T/t.csv"
    run "$CAVSIM" summarize "$T/t.csv" --csv
    assert_failure 2
    small_sweep "$T/t.csv" 2> /dev/null
    run "$CAVSIM" summarize "$T/t.csv" --csv
    assert_success
}

@test "summarize of a torn file a running sweep holds: names the sweep's pid" {
    small_sweep "$T/t.csv"
    head -c -60 "$T/t.csv" > "$T/cut" && cat "$T/cut" > "$T/t.csv"
    "$PYTHON" -c 'import fcntl, sys, time; f = open(sys.argv[1], "a"); fcntl.lockf(f, fcntl.LOCK_EX); open(sys.argv[2], "w").close(); time.sleep(30)' \
        "$T/t.csv.lock" "$T/locked" &
    holder=$!
    i=0
    while [ ! -e "$T/locked" ] && [ $i -lt 200 ]; do sleep 0.05; i=$((i + 1)); done
    run "$CAVSIM" summarize "$T/t.csv"
    kill $holder
    wait $holder || true
    assert_failure 2
    assert_output --partial "the last row is still being written by a running sweep (pid $holder)"
}

@test "merge of a shard cut short mid-row is refused (not merged without its row)" {
    small_sweep "$T/a.csv"
    head -c -60 "$T/a.csv" > "$T/cut" && cat "$T/cut" > "$T/a.csv"
    run "$CAVSIM" merge "$T/m.csv" "$T/a.csv"
    assert_failure 2
    assert_output --partial "the last row is cut short"
    [ ! -e "$T/m.csv" ] && [ ! -e "$T/m.csv.lock" ] && [ ! -e "$T/m.csv.meta" ]
}

# ---- the delay ratio where case none has (almost) no delay ----

# The issue's sweep: waves of at most 1 s, 20 draws at G 0.5, p_p 0.1.
few_waves() {
    "$CAVSIM" sweep scenarios/paper.ini --set waves_min=0 --set waves_max=1 --runs 20 \
        --set sweep.gap_km=0.5 --set sweep.p_probe=0.1 --jobs 2 --quiet --out "$T/fw.csv"
}

@test "delay ratio: empty exactly where TTS_unc - TTS_min < 1 veh h, else the formula (none: 1)" {
    few_waves
    # per run: case none's tts is TTS_unc; columns 5 run, 7 case, 8 tts, 9 tts_min, 10 ratio
    # (printed to 10 digits: the formula from them agrees to 1e-6)
    run awk -F, 'NR == FNR { if (FNR > 1 && $7 == "none") unc[$5] = $8; next }
        FNR > 1 && $7 == "none" { if ($10 != 1) bad++; next }
        FNR > 1 { d = unc[$5] - $9; if (d < 1) { if ($10 != "") bad++; empty++ }
                  else { want = ($8 - $9) / d; e = $10 - want
                         if ($10 == "" || e > 1e-6 || e < -1e-6) bad++; full++ } }
        END { printf "%d %d %d\n", bad, (empty > 0), (full > 0) }' "$T/fw.csv" "$T/fw.csv"
    assert_output "0 1 1"
}

@test "summarize --csv counts the rows with a delay ratio (delay_runs)" {
    few_waves
    "$CAVSIM" summarize "$T/fw.csv" --csv > "$T/s.csv"
    col=$(head -n 1 "$T/s.csv" | tr , '\n' | grep -n '^delay_runs$' | cut -d: -f1)
    [ -n "$col" ] || fail "no delay_runs column"
    for c in predefined full; do
        want=$(awk -F, -v c=$c 'NR > 1 && $7 == c && $10 != "" { n++ } END { print n + 0 }' "$T/fw.csv")
        got=$(awk -F, -v c=$c -v k="$col" '$5 == c { print $k }' "$T/s.csv")
        [ "$got" = "$want" ] || fail "$c: delay_runs $got, the rows have $want"
    done
}

@test "summarize's table says how many rows had no delay ratio (hand-made rows)" {
    small_sweep "$T/h.csv"
    # empty the delay ratio of 3 rows of run 1 at G 0.5, p_p 0.1 (not case none's)
    awk -F, 'BEGIN { OFS = "," } NR > 1 && $2 == 0.5 && $3 == 0.1 && $5 == 1 && $7 != "none" && n < 3 { $10 = ""; n++ } { print }' \
        "$T/h.csv" > "$T/h2.csv"
    before=$(awk -F, 'NR > 1 && $10 == "" { n++ } END { print n + 0 }' "$T/h.csv")
    total=$(($(wc -l < "$T/h.csv") - 1))
    cat "$T/h2.csv" > "$T/h.csv"
    run "$CAVSIM" summarize "$T/h.csv"
    assert_success
    assert_output --partial "($((before + 3)) of $total rows without a delay ratio, their case none delayed under 1 veh h: left out of the medians)"
}

# ---- merge checks every grid setting, --runs too ----

@test "merge refuses shards of different --runs, naming the shard and the setting" {
    "$CAVSIM" sweep "$S" --runs 2 --shard 1/2 --jobs 1 --quiet --out "$T/p1.csv"
    "$CAVSIM" sweep "$S" --runs 3 --shard 2/2 --jobs 1 --quiet --out "$T/p2.csv"
    run "$CAVSIM" merge "$T/m.csv" "$T/p1.csv" "$T/p2.csv"
    assert_failure 2
    assert_output "cavsim: $T/p2.csv: refusing to mix sweeps: $T/p1.csv.meta has runs=2 but $T/p2.csv.meta has runs=3 (the shards of one sweep have one --runs)"
    [ ! -e "$T/m.csv" ] && [ ! -e "$T/m.csv.lock" ] && [ ! -e "$T/m.csv.meta" ]
}

# ---- a refused sweep or merge creates nothing ----

@test "a sweep refused (another scenario in FILE) creates no FILE.lock" {
    small_sweep "$T/o.csv"
    rm "$T/o.csv.lock"
    cp "$T/o.csv.meta" "$T/meta.before"
    run "$CAVSIM" sweep "$S" --runs 2 --jobs 1 --quiet --set road_km=5 --out "$T/o.csv"
    assert_failure 2
    [ ! -e "$T/o.csv.lock" ]
    assert_same "$T/o.csv.meta" "$T/meta.before"
}

@test "a sweep whose plant will not open (no SUMO network here) leaves no FILE, FILE.meta or FILE.lock" {
    mkdir "$T/cwd"
    cd "$T/cwd"
    run "$CAVSIM" sweep "$ROOT/$S" --plant sumo --runs 1 --jobs 1 --quiet --out "$T/cwd/o.csv"
    assert_failure 1
    assert_output --partial "build/sumo/freeway.net.xml: sumo-net: cannot read the SUMO network"
    [ "${#lines[@]}" -eq 1 ]
    run ls -A "$T/cwd"
    assert_output ""
    # a FILE.lock already there (its FILE removed since) is not this sweep's
    # to remove: kept (holding, as always, the pid of its last holder)
    printf '4242\n' >"$T/cwd/o.csv.lock"
    run "$CAVSIM" sweep "$ROOT/$S" --plant sumo --runs 1 --jobs 1 --quiet --out "$T/cwd/o.csv"
    assert_failure 1
    run ls -A "$T/cwd"
    assert_output "o.csv.lock"
    cd "$ROOT"
}

@test "a --fill-in refused (nothing to fill) creates no FILE.lock or FILE.meta" {
    run "$CAVSIM" sweep "$S" --runs 2 --jobs 1 --quiet --fill-in --out "$T/o.csv"
    assert_failure 2
    run ls "$T"
    assert_output ""
}

@test "a merge refused (a missing input) creates no OUT.lock or OUT.meta" {
    run "$CAVSIM" merge "$T/m.csv" "$T/missing.csv"
    assert_failure 2
    run ls "$T"
    assert_output ""
}

@test "sweep --out '': exit 2, one line, nothing written in the working directory" {
    mkdir "$T/cwd"
    cd "$T/cwd"
    run "$CAVSIM" sweep "$ROOT/$S" --runs 2 --jobs 1 --quiet --out ""
    cd "$ROOT"
    assert_failure 2
    assert_output "cavsim: sweep: --out: expected a file, got an empty path (see 'cavsim sweep --help')"
    run ls -A "$T/cwd"
    assert_output ""
}

@test "merge '' a.csv: exit 2, nothing written" {
    small_sweep "$T/a.csv"
    mkdir "$T/cwd"
    cd "$T/cwd"
    run "$CAVSIM" merge "" "$T/a.csv"
    cd "$ROOT"
    assert_failure 2
    run ls -A "$T/cwd"
    assert_output ""
}
