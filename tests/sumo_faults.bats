#!/usr/bin/env bats
# sumo_faults.bats - a TraCI run or sweep ended by a signal leaves nothing
# behind (issue 23, finding 3):
#  - no sumo process of that run is left, even one that ignores TERM and INT
#    (as SUMO does inside accept(), between listening and the client's
#    connect) and even after a SIGKILL of cavsim or of its sweep worker;
#  - no file in the temporary directory (SUMO's log has no name there);
#  - a sweep says why it stopped in one line, releases OUT.lock, and the
#    same command then finishes it;
#  - a SUMO that dies in the middle of a sweep is one line naming SUMO, and
#    the rows already written stay.
# The moment before the client connects is widened by a wrapper given as
# --sumo-binary: it ignores TERM and INT, says it started, sleeps 2 s and
# then execs the real sumo under a name unique to the test (pgrep -f finds
# it, and finds nothing of another test's).
load helper

SCN=scenarios/short.ini
# 0.05 h of short.ini (180 s, 50 steps; its wave within the first 0.02 h):
# what is checked is where the signal or the kill falls (before SUMO
# connects: the wrapper's sleep; after the first job: its rows on disk)
# and what is left after it, none of which grows with the length; a job
# (a SUMO run of each case) still lasts ~2 s, far longer than the 0.05 s
# in which sumo-dies' watcher sees the first job's rows.
GRID=(--set sweep.gap_km=0.5 --set sweep.p_probe=0.1 --set duration_h=0.05 --set wave_start_max_h=0.02)

setup() {
    MARK="cavsim-fault-$$-$BATS_TEST_NUMBER-$RANDOM"
    export FAULT_MARK=$MARK FAULT_DIR=$T
    export TMPDIR=$T/tmp
    mkdir -p "$TMPDIR"
    WRAP=$T/sumo-wrapper
    cat > "$WRAP" <<'EOF'
#!/bin/bash
trap '' TERM INT
echo $$ >> "$FAULT_DIR/started"
sleep 2
exec -a "sumo-$FAULT_MARK" sumo "$@"
EOF
    chmod +x "$WRAP"
}

teardown() {
    # whatever a failed test left: only this test's processes, by pid
    local p
    for p in $(pgrep -f -- "$MARK") $(pgrep -f -- "$WRAP"); do kill -9 "$p" 2> /dev/null || true; done
}

# start_bg ARGS...: cavsim ARGS in its own process group ($PID is its pid
# and group), stderr in $T/err.
start_bg() {
    # (env: a background job of a script starts with SIGINT ignored)
    setsid env --default-signal=INT "$CAVSIM" "$@" > "$T/out" 2> "$T/err" &
    PID=$!
}

# wait_started: until the wrapper runs (at most 20 s); $STARTED_MS is
# when it was seen running, no earlier than the start of its sleep.
wait_started() {
    local i=0
    while [ ! -s "$T/started" ] && [ $i -lt 200 ]; do sleep 0.1; i=$((i + 1)); done
    [ -s "$T/started" ] || fail "the sumo wrapper did not start: $(cat "$T/err")"
    STARTED_MS=$(($(date +%s%N) / 1000000))
}

# wait_exit: until cavsim has exited (at most 30 s); its status in $RC.
wait_exit() {
    local i=0
    while kill -0 "$PID" 2> /dev/null && [ $i -lt 300 ]; do sleep 0.1; i=$((i + 1)); done
    kill -0 "$PID" 2> /dev/null && fail "cavsim still runs 30 s after the signal"
    RC=0
    wait "$PID" || RC=$?
}

# assert_nothing_left: past the wrapper's sleep, no process of this test and
# no file in its TMPDIR.  (2.5 s after the wrapper was seen running, so 0.5 s
# past the end of its sleep, when a wrapper left would have become a sumo:
# the time since, spent on the signal and the exit, is not slept again.)
assert_nothing_left() {
    local left=$((STARTED_MS + 2500 - $(date +%s%N) / 1000000))
    [ $left -le 0 ] || sleep "$((left / 1000)).$(printf %03d $((left % 1000)))"
    run pgrep -af -- "$MARK"
    [ -z "$output" ] || fail "a sumo is left: $output"
    run pgrep -af -- "$WRAP"
    [ -z "$output" ] || fail "the wrapper is left: $output"
    run ls -A "$TMPDIR"
    [ -z "$output" ] || fail "left in TMPDIR: $output"
}

run_traci() {
    start_bg run "$SCN" --plant sumo --sumo-backend traci --sumo-binary "$WRAP" --case none \
        --out "$T/o"
}

sweep_traci() { # sweep_traci JOBS [BINARY]
    start_bg sweep "$SCN" --plant sumo --sumo-backend traci --sumo-binary "${2:-$WRAP}" \
        --runs 2 "${GRID[@]}" --jobs "$1" --quiet --out "$T/s.csv"
}

# assert_resumes: the same sweep with the real sumo finishes the file (the
# lock was released): 2 runs x 5 cases and the header.
assert_resumes() {
    run "$CAVSIM" sweep "$SCN" --plant sumo --sumo-backend traci --runs 2 "${GRID[@]}" \
        --jobs 1 --quiet --out "$T/s.csv"
    assert_success
    assert_lines_count "$T/s.csv" 11
}

@test "run: SIGKILL of cavsim before SUMO connects leaves no sumo and no temp file" {
    run_traci
    wait_started
    kill -KILL "$PID"
    wait_exit
    [ "$RC" -ne 0 ]
    assert_nothing_left
}

@test "run: SIGTERM to the group before SUMO connects: exit non-zero, nothing left" {
    run_traci
    wait_started
    kill -TERM -- "-$PID"
    wait_exit
    [ "$RC" -ne 0 ]
    assert_nothing_left
}

@test "run: SIGINT to the group before SUMO connects: exit non-zero, nothing left" {
    run_traci
    wait_started
    kill -INT -- "-$PID"
    wait_exit
    [ "$RC" -ne 0 ]
    assert_nothing_left
}

@test "sweep --jobs 1: SIGTERM to the group before SUMO connects: one line, nothing left, resumes" {
    sweep_traci 1
    wait_started
    kill -TERM -- "-$PID"
    wait_exit
    [ "$RC" -ne 0 ]
    assert_one_line "$T/err" "interrupted by signal 15"
    assert_nothing_left
    assert_resumes
}

@test "sweep --jobs 2: SIGINT to the group before SUMO connects: one line, nothing left, resumes" {
    sweep_traci 2
    wait_started
    kill -INT -- "-$PID"
    wait_exit
    [ "$RC" -ne 0 ]
    assert_one_line "$T/err" "interrupted by signal 2"
    assert_nothing_left
    assert_resumes
}

@test "sweep --jobs 1: SIGKILL of the worker before SUMO connects: one line, nothing left, resumes" {
    sweep_traci 1
    wait_started
    local worker
    worker=$(pgrep -P "$PID")
    [ -n "$worker" ]
    kill -KILL "$worker"
    wait_exit
    [ "$RC" -eq 1 ]
    assert_one_line "$T/err" "worker 1 died of signal 9"
    assert_nothing_left
    assert_resumes
}

@test "sweep: a SUMO killed after the first job: exit 1, one line naming SUMO, the first job's rows stay" {
    # this sumo is killed as soon as the first job's 5 rows are in the file
    cat > "$T/sumo-dies" <<'EOF'
#!/bin/bash
out=$FAULT_DIR/s.csv
( while [ "$(wc -l < "$out" 2> /dev/null || echo 0)" -lt 6 ]; do sleep 0.05; done
  kill -9 $$ ) &
exec -a "sumo-$FAULT_MARK" sumo "$@"
EOF
    chmod +x "$T/sumo-dies"
    start_bg sweep "$SCN" --plant sumo --sumo-backend traci --sumo-binary "$T/sumo-dies" \
        --runs 2 "${GRID[@]}" --jobs 1 --quiet --out "$T/s.csv"
    wait_exit
    [ "$RC" -eq 1 ]
    assert_one_line "$T/err" "[Ss][Uu][Mm][Oo]"
    assert_lines_count "$T/s.csv" 6
    [ "$(last_byte "$T/s.csv")" = '\n' ]
    run awk -F, 'NR > 1 && $5 != 0 { bad++ } END { print bad + 0 }' "$T/s.csv"
    assert_output 0
    run ls -A "$TMPDIR"
    assert_output ""
    assert_resumes
}

# ---- the network cache (issue 31, finding 17) ----

# corridor_run OUT: a short SUMO run of the on-ramp corridor into OUT
corridor_run() {
    "$CAVSIM" run scenarios/corridor_onramp.ini --plant sumo --set duration_h=0.05 \
        --set wave_start_max_h=0.01 --set onramp_t_h=0 --set onramp_vehh=1200 --out "$1"
}

@test "a cached network is trusted by its record, not its name: swapped refused, FIFO refused at once" {
    own_sumo_dir
    run corridor_run "$T/a"
    assert_success
    local net
    net=$(ls build/sumo/corridor_*.net.xml)
    run cat "$net.sum"
    assert_line --index 0 "cavsim network record"
    assert_line --index 2 --regexp '^net [0-9a-f]{16}$'
    # the same edge ids, another speed: refused in one line, not run
    cp "$net" "$T/net.bak"
    sed -i 's/speed="27.78"/speed="20.00"/' "$net"
    run corridor_run "$T/b"
    assert_failure 2
    assert_output "cavsim: $net: sumo-net: not the network cavsim built here (its bytes differ from those recorded in $net.sum): not using it; remove both to have it built again"
    [ ! -s "$T/b/summary.csv" ]
    # a FIFO at the name: refused at once, never opened (SUMO would wait for a writer)
    rm "$net"
    mkfifo "$net"
    run timeout 30 bash -c "$(declare -f corridor_run); CAVSIM='$CAVSIM' corridor_run '$T/c'"
    assert_failure 1
    assert_output "cavsim: $net: sumo-net: a cached network that is not a regular file (a FIFO, device or directory): not using it; remove it to have it built again"
    # a network without its record (an older cavsim's cache) is built again, and used
    rm "$net" "$net.sum"
    cp "$T/net.bak" "$net"
    run corridor_run "$T/d"
    assert_success
    [ -s "$net.sum" ]
    run corridor_run "$T/e"
    assert_success
}
