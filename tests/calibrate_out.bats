#!/usr/bin/env bats
# calibrate_out.bats - `cavsim calibrate --out FILE` writes FILE as run,
# sweep and merge write theirs (issue 31, finding 1): a file that is not a
# calibration (a sweep's CSV, a scenario) is refused with FILE untouched;
# the rows go to a temporary beside FILE, renamed over it at the end; SIGINT
# or SIGTERM mid-calibration exits 128 + N with the old FILE byte for byte
# and no temporary left.
load helper

S=scenarios/short.ini

# An old calibration: its header and a row, as calibrate writes them.
old_calibration() {
    printf 'quantity,value,unit,ctm,comment\nv_free,99.5,km/h,100,from an earlier run\n' > "$T/cal.csv"
    cp "$T/cal.csv" "$T/cal.before"
}

@test "calibrate --out: a sweep's CSV is refused before anything runs, unchanged, exit 2" {
    "$CAVSIM" sweep "$S" --runs 1 --set sweep.gap_km=1 --set sweep.p_probe=0.1 --quiet \
        --out "$T/sweep.csv"
    cp "$T/sweep.csv" "$T/sweep.before"
    run "$CAVSIM" calibrate "$S" --out "$T/sweep.csv"
    assert_failure 2
    assert_output --partial "cavsim: $T/sweep.csv: --out: not a file of cavsim calibrate (nothing written"
    cmp "$T/sweep.csv" "$T/sweep.before"
    run ls "$T"
    refute_output --partial ".tmp."
}

@test "calibrate --out: a scenario file is refused, unchanged, exit 2" {
    cp "$S" "$T/x.ini"
    run "$CAVSIM" calibrate "$S" --out "$T/x.ini"
    assert_failure 2
    assert_output --partial "cavsim: $T/x.ini: --out: not a file of cavsim calibrate"
    cmp "$T/x.ini" "$S"
    run ls -A "$T"
    assert_output "x.ini"
}

@test "calibrate --out: a symlink as FILE is refused, its target unchanged" {
    old_calibration
    ln -s "$T/cal.csv" "$T/link.csv"
    run "$CAVSIM" calibrate "$S" --out "$T/link.csv"
    assert_failure
    cmp "$T/cal.csv" "$T/cal.before"
    [ -L "$T/link.csv" ]
}

# calibrating SIG: start a calibration into the old FILE, wait until its
# temporary holds the header (SUMO is measuring), send SIG; $stopped its
# exit status, its stderr in $T/stop.err.
calibrating() {
    "$CAVSIM" calibrate "$S" --out "$T/cal.csv" > "$T/stop.out" 2> "$T/stop.err" &
    local pid=$! seen="" waited=0
    while [ -z "$seen" ] && [ $waited -lt 600 ] && kill -0 $pid 2> /dev/null; do
        for f in "$T"/cal.csv.tmp.*; do
            if [ -f "$f" ] && head -1 "$f" | grep -qx 'quantity,value,unit,ctm,comment'; then
                seen=$f
            fi
        done
        sleep 0.1
        waited=$((waited + 1))
    done
    [ -n "$seen" ] || { kill -KILL $pid 2> /dev/null || true; fail "no temporary was seen"; }
    kill -"$1" $pid
    stopped=0
    wait $pid || stopped=$?
}

@test "calibrate --out: SIGINT mid-calibration: exit 130, the old FILE as it was, no temporary" {
    old_calibration
    calibrating INT
    [ "$stopped" -eq 130 ] || fail "exit status $stopped: $(cat "$T/stop.err")"
    run cat "$T/stop.err"
    assert_output --partial "interrupted by signal 2"
    cmp "$T/cal.csv" "$T/cal.before"
    [ ! -s "$T/stop.out" ] # nothing claims a calibration was written
    run ls -A "$T"
    assert_output "$(printf 'cal.before\ncal.csv\nstop.err\nstop.out')"
}

@test "calibrate --out: SIGTERM mid-calibration: exit 143, the old FILE as it was, no temporary" {
    old_calibration
    calibrating TERM
    [ "$stopped" -eq 143 ] || fail "exit status $stopped: $(cat "$T/stop.err")"
    run cat "$T/stop.err"
    assert_output --partial "interrupted by signal 15"
    cmp "$T/cal.csv" "$T/cal.before"
    run ls -A "$T"
    assert_output "$(printf 'cal.before\ncal.csv\nstop.err\nstop.out')"
}
