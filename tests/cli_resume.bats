#!/usr/bin/env bats
# cli_resume.bats - a sweep cut short and resumed: killed mid-write (a torn
# last line, by the test hook --stop-after-jobs), a real SIGKILL and a
# SIGTERM; the resumed file has every key once and keeps the rows written
# before byte for byte.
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
    short_sweep_keys "$F/keys.expected"
    short_sweep full "$F/full.csv"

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
