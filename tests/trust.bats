#!/usr/bin/env bats
# trust.bats - what a file may do (README, "Trust"), reused output
# directories, empty output paths and the output-size limit:
#  - a params.ini or a scenario file naming a program (sumo-binary, a script
#    here that would write a marker), SUMO's own options (sumo-args writing a
#    file outside the output directory) or a screenshot directory is refused,
#    exit 2, one line per option naming file, line and option, and the
#    command line to type; nothing runs and nothing is written;
#  - a real TraCI run's params.ini, redone with the printed command, gives
#    the same summary;
#  - a scenario may lower max_output_mb, not raise it;
#  - a compare or run into a directory of its own kind replaces it whole (no
#    case directory or SUMO output of the earlier draw left); a directory of
#    another kind or with other files is refused, untouched; a failed run
#    leaves the old directory as it was;
#  - --out "" is exit 2 with no file written, for run, compare, sweep, merge;
#  - the output limit: refused before writing when steps x cells must pass
#    it, else stopped at the limit with whole rows (exit 1);
#  - a FIFO named as a scenario is refused at once (exit 2), not waited on;
#  - SIGTERM or SIGINT mid-run or mid-compare: the old directory as it was,
#    no temporary left, exit 128+N; a temporary a SIGKILL left is removed by
#    the next command into DIR, one of a command still running is left and
#    named.
load helper

S=scenarios/short.ini

# evil_ini FILE: a params.ini of short.ini whose #@run lines ask for a SUMO
# over TraCI started from $T/sumo (a script that writes $T/marker), SUMO's
# fcd output outside the output directory and screenshots into $T/shots.
evil_ini() {
    printf '#!/bin/sh\ntouch "%s/marker"\nexit 1\n' "$T" > "$T/sumo"
    chmod +x "$T/sumo"
    {
        echo "# written by cavsim"
        echo "#@run case = none"
        echo "#@run plant = sumo"
        echo "#@run sumo-backend = traci"
        echo "#@run sumo-binary = $T/sumo"
        echo "#@run sumo-args = --fcd-output $T/outside.xml"
        echo "#@run screenshots = $T/shots:1"
        echo "#@run sumo-step = 0.6"
        grep -v '^[#;]' "$S"
    } > "$1"
}

@test "trust: a params.ini naming a program, SUMO options and a directory is refused" {
    evil_ini "$T/params.ini"
    run "$CAVSIM" run "$T/params.ini" --out "$T/o"
    assert_failure 2
    [ ! -e "$T/marker" ] || fail "the file's sumo-binary was started"
    [ ! -e "$T/outside.xml" ] && [ ! -e "$T/shots" ] && [ ! -e "$T/o" ]
    assert_line --index 0 "cavsim: $T/params.ini:4: sumo-backend: not applied: a file may not start a program, open a connection or name a path; only the command line can (README, Trust)"
    assert_line --index 1 --regexp "^cavsim: $T/params.ini:5: sumo-binary: not applied"
    assert_line --index 2 --regexp "^cavsim: $T/params.ini:6: sumo-args: not applied"
    assert_line --index 3 --regexp "^cavsim: $T/params.ini:7: screenshots: not applied"
    assert_line --index 4 "cavsim: $T/params.ini: to redo this run, check those values and type: $CAVSIM run $T/params.ini --out $T/o --sumo-backend traci --sumo-binary $T/sumo --sumo-args '--fcd-output $T/outside.xml' --screenshots $T/shots:1"
    [ "${#lines[@]}" -eq 5 ]
}

@test "trust: a scenario file with #@run lines is refused the same way" {
    evil_ini "$T/scn.ini"
    sed -i 's/^# written by cavsim$/; my scenario/' "$T/scn.ini"
    run "$CAVSIM" run "$T/scn.ini" --case adaptive --out "$T/o"
    assert_failure 2
    [ ! -e "$T/marker" ] && [ ! -e "$T/o" ] && [ ! -e "$T/outside.xml" ]
    assert_line --index 1 --regexp "^cavsim: $T/scn.ini:5: sumo-binary: not applied"
}

@test "trust: an option typed on the command line stands in for the file's" {
    evil_ini "$T/params.ini"
    # --plant ctm: the file's SUMO options do not apply at all
    run "$CAVSIM" run "$T/params.ini" --plant ctm --out "$T/ctm"
    assert_success
    [ ! -e "$T/marker" ] && [ -f "$T/ctm/summary.csv" ]
    # typed, a refused option no longer stops the run: only the untyped ones are listed
    run "$CAVSIM" run "$T/params.ini" --sumo-backend traci --sumo-args "-v" --out "$T/typed"
    assert_failure 2
    assert_line --index 0 --regexp "^cavsim: $T/params.ini:5: sumo-binary: not applied"
    assert_line --index 1 --regexp "^cavsim: $T/params.ini:7: screenshots: not applied"
    assert_line --index 2 --regexp " --sumo-args -v --out $T/typed --sumo-binary $T/sumo --screenshots $T/shots:1\$"
    [ ! -e "$T/marker" ] && [ ! -e "$T/typed" ]
}

@test "trust: a scenario key naming a program is an unknown key" {
    { grep -v '^[#;]' "$S"; echo "sumo-binary = $T/sumo"; } > "$T/k.ini"
    run "$CAVSIM" run "$T/k.ini" --out "$T/o"
    assert_failure 2
    assert_output --regexp "^cavsim: $T/k.ini:[0-9]+: sumo-binary: unknown key"
    [ ! -e "$T/o" ]
}

@test "trust: a file may lower max_output_mb, not raise it; --set may" {
    { grep -v '^[#;]' "$S" | sed 's/^\[run\]$/[run]\nmax_output_mb = 5000/'; } > "$T/big.ini"
    run "$CAVSIM" run "$T/big.ini" --out "$T/o"
    assert_failure 2
    assert_output --regexp "^cavsim: $T/big.ini:[0-9]+: max_output_mb: a file may lower the output limit, not raise it above 1024 MB \(type --set max_output_mb=5000"
    [ ! -e "$T/o" ]
    run "$CAVSIM" run "$T/big.ini" --set max_output_mb=5000 --out "$T/o"
    assert_success
    grep -qx 'max_output_mb = 5000' "$T/o/params.ini"
    # the params.ini of that run needs the --set again
    run "$CAVSIM" run "$T/o/params.ini" --out "$T/o2"
    assert_failure 2
    run "$CAVSIM" run "$T/o/params.ini" --set max_output_mb=5000 --out "$T/o2"
    assert_success
    { grep -v '^[#;]' "$S" | sed 's/^\[run\]$/[run]\nmax_output_mb = 0.5/'; } > "$T/small.ini"
    run "$CAVSIM" run "$T/small.ini" --out "$T/s"
    assert_success
}

@test "trust: a TraCI run's params.ini is redone exactly with the command it prints" {
    "$CAVSIM" run "$S" --plant sumo --sumo-backend traci --case predefined --out "$T/a" > /dev/null
    run "$CAVSIM" run "$T/a/params.ini" --out "$T/b"
    assert_failure 2
    assert_line --index 0 --regexp "^cavsim: $T/a/params.ini:[0-9]+: sumo-backend: not applied"
    cmd=${lines[1]#*type: }
    [ "$cmd" = "$CAVSIM run $T/a/params.ini --out $T/b --sumo-backend traci" ]
    eval "$cmd" > /dev/null
    diff <(cut -d, -f1-23 "$T/a/summary.csv") <(cut -d, -f1-23 "$T/b/summary.csv")
    cmp "$T/a/density.csv" "$T/b/density.csv"
    diff <(grep -v '^# written\|^; read from' "$T/a/params.ini") \
        <(grep -v '^# written\|^; read from' "$T/b/params.ini")
}

# (0.05 h of short.ini, its wave in the first 0.02 h: which directories a
# compare leaves does not depend on how long its runs are)
@test "outputs: a compare into a compare directory replaces it whole" {
    local short=(--set duration_h=0.05 --set wave_start_max_h=0.02)
    "$CAVSIM" compare "$S" --seed 30 --case predefined "${short[@]}" --out "$T/D" > /dev/null
    [ -d "$T/D/ctm/predefined" ] && [ -d "$T/D/sumo/predefined" ]
    "$CAVSIM" compare "$S" --seed 31 --case adaptive "${short[@]}" --out "$T/D" > /dev/null
    [ ! -e "$T/D/ctm/predefined" ] || fail "seed 30's case directory left in D"
    [ ! -e "$T/D/sumo/predefined" ]
    [ -f "$T/D/ctm/adaptive/summary.csv" ] && [ -f "$T/D/sumo/none/summary.csv" ]
    run cut -d, -f3 "$T/D/compare.csv"
    assert_output "$(printf 'seed\n31\n31\n31\n31')"
    run ls "$T"
    assert_output "D"
}

@test "outputs: a run with --sumo-output leaves no D/sumo behind a later run" {
    "$CAVSIM" run "$S" --plant sumo --sumo-output tripinfo --out "$T/D" > /dev/null
    [ -f "$T/D/sumo/none/tripinfo.xml" ]
    "$CAVSIM" run "$S" --out "$T/D" > /dev/null
    [ ! -e "$T/D/sumo" ] || fail "D/sumo left behind"
    run cut -d, -f2 "$T/D/summary.csv"
    assert_output "$(printf 'plant\nctm')"
}

@test "outputs: a directory of another kind or with other files is refused, untouched" {
    mkdir "$T/mine"
    echo precious > "$T/mine/notes.txt"
    run "$CAVSIM" run "$S" --out "$T/mine"
    assert_failure 2
    assert_output "cavsim: $T/mine: --out: not the directory of a cavsim run: it holds notes.txt (nothing written; a run replaces only a directory of its own kind or an empty one)"
    run ls "$T/mine"
    assert_output "notes.txt"
    "$CAVSIM" run "$S" --out "$T/r" > /dev/null
    cp -r "$T/r" "$T/r.before"
    run "$CAVSIM" compare "$S" --case full --out "$T/r"
    assert_failure 2
    assert_output --regexp "^cavsim: $T/r: --out: not the directory of a cavsim compare"
    diff -r "$T/r" "$T/r.before"
    run ls "$T"
    assert_output "$(printf 'mine\nr\nr.before')"
}

@test "outputs: a failed run leaves the old directory as it was" {
    "$CAVSIM" run "$S" --out "$T/r" > /dev/null
    cp -r "$T/r" "$T/r.before"
    run "$CAVSIM" run "$S" --seed 9 --set max_output_mb=0.1 --out "$T/r"
    assert_failure 1
    assert_output --regexp "^cavsim: $T/r/density.csv: max_output_mb: .*\(the old directory is left as it was\)$"
    diff -r "$T/r" "$T/r.before"
    run ls "$T"
    assert_output "$(printf 'r\nr.before')"
}

@test "empty --out: run, compare, sweep and merge exit 2 and write nothing" {
    cd "$T"
    for cmd in run compare sweep; do
        run "$CAVSIM" "$cmd" "$ROOT/$S" --out ""
        assert_failure 2
        assert_output --regexp "^cavsim: $cmd: --out: expected a (directory|file), got an empty path"
    done
    "$CAVSIM" sweep "$ROOT/$S" --runs 1 --jobs 1 --quiet --out "$T/in.csv"
    mkdir sub && cd sub
    run "$CAVSIM" merge "" "$T/in.csv"
    assert_failure 2
    assert_output "cavsim: merge: expected file names, got an empty path (see 'cavsim merge --help')"
    run ls -A "$T/sub"
    assert_output ""
    run ls -A "$T"
    assert_output "$(printf 'in.csv\nin.csv.lock\nin.csv.meta\nsub')"
}

@test "output limit: a run that must pass it is refused before anything is written" {
    run timeout 20 "$CAVSIM" run "$S" --set step_s=1e-4 --out "$T/big"
    assert_failure 2
    assert_output "cavsim: $T/big/density.csv: max_output_mb: the run's tables would pass the output limit of 1024 MB (at least 1728 MB: 20 cells x 7200000 steps); nothing written (--set max_output_mb=N to allow more)"
    [ ! -e "$T/big" ]
}

@test "output limit: a run past it stops with whole rows, exit 1" {
    run "$CAVSIM" run "$S" --set max_output_mb=0.1 --out "$T/lim"
    assert_failure 1
    assert_output --regexp "^cavsim: $T/lim/density.csv: max_output_mb: the run's tables passed the output limit of 0.1 MB at t = [0-9.]+ s: stopped, whole rows kept"
    [ ! -e "$T/lim/summary.csv" ]
    total=$(cat "$T/lim"/*.csv | wc -c)
    [ "$total" -gt 100000 ] && [ "$total" -lt 110000 ] || fail "tables hold $total bytes"
    for f in density estimate cavs waves; do
        [ -z "$(tail -c 1 "$T/lim/$f.csv")" ] || fail "$f.csv ends in a torn row"
        awk -F, -v n="$(head -1 "$T/lim/$f.csv" | tr -cd , | wc -c)" \
            'NF != n + 1 { exit 1 }' "$T/lim/$f.csv" || fail "$f.csv has a short row"
    done
}

@test "a FIFO as the scenario: run, compare and sweep exit 2 at once (they waited for a writer)" {
    mkfifo "$T/fifo.ini"
    for cmd in run compare sweep; do
        out="$T/o"
        [ "$cmd" = sweep ] && out="$T/o.csv"
        run timeout 20 "$CAVSIM" "$cmd" "$T/fifo.ini" --out "$out"
        assert_failure 2
        assert_output "cavsim: $T/fifo.ini: refused: a FIFO, not a regular file"
    done
    run ls "$T"
    assert_output "fifo.ini"
}

# catch_writing CMD...: start CMD (writing $T/D) in the background and, as
# soon as a temporary D.tmp.* not there before holds its lock file, stop it
# (SIGSTOP); $pid is the command, $seen its temporary, $T/stop.err its stderr.
catch_writing() {
    local before f
    before=$(ls -d "$T"/D.tmp.* 2> /dev/null || true)
    "$@" > /dev/null 2> "$T/stop.err" &
    pid=$!
    seen=""
    while [ -z "$seen" ] && kill -0 $pid 2> /dev/null; do
        for f in "$T"/D.tmp.*; do
            if [ -f "$f/.cavsim.lock" ] && ! grep -qxF "$f" <<< "$before"; then seen=$f; fi
        done
    done
    kill -STOP $pid 2> /dev/null || true
    [ -n "$seen" ] || { wait $pid || true; fail "the command was not caught writing"; }
}

# signal_mid_run SIG CMD...: catch_writing CMD, send SIG, let it go on;
# $stopped its exit status.
signal_mid_run() {
    local sig=$1
    shift
    catch_writing "$@"
    kill -"$sig" $pid
    if [ "$sig" = KILL ]; then
        # SIGKILL ends even a stopped process, and the shell may have reaped
        # it already: then there is nothing left to continue
        kill -CONT $pid 2> /dev/null || true
    else
        kill -CONT $pid # a stopped process holds TERM or INT until continued
    fi
    stopped=0
    wait $pid || stopped=$?
}

@test "outputs: SIGTERM or SIGINT mid-run: the old directory as it was, no temporary left, exit 128+N" {
    "$CAVSIM" run "$S" --out "$T/D" > /dev/null
    cp -r "$T/D" "$T/D.before"
    for sig in TERM INT; do
        signal_mid_run $sig "$CAVSIM" run "$S" --set duration_h=20 --out "$T/D"
        n=$(kill -l $sig)
        [ "$stopped" -eq $((128 + n)) ] || fail "$sig: exit status $stopped"
        run cat "$T/stop.err"
        assert_output "cavsim: $T/D: interrupted by signal $n (the old directory is left as it was)"
        diff -r "$T/D" "$T/D.before"
        run ls -A "$T"
        assert_output "$(printf 'D\nD.before\nstop.err')"
    done
}

@test "outputs: SIGTERM mid-compare: the old compare as it was, no temporary left" {
    "$CAVSIM" compare "$S" --case predefined --out "$T/D" > /dev/null
    cp -r "$T/D" "$T/D.before"
    signal_mid_run TERM "$CAVSIM" compare "$S" --case full --set duration_h=20 --out "$T/D"
    [ "$stopped" -eq 143 ] || fail "exit status $stopped"
    run cat "$T/stop.err"
    assert_output "cavsim: $T/D: interrupted by signal 15 (the old directory is left as it was)"
    diff -r "$T/D" "$T/D.before"
    run ls -A "$T"
    assert_output "$(printf 'D\nD.before\nstop.err')"
}

@test "outputs: a killed run's temporary goes with the next run into DIR; a running one's is left, named" {
    "$CAVSIM" run "$S" --out "$T/D" > /dev/null
    signal_mid_run KILL "$CAVSIM" run "$S" --set duration_h=20 --out "$T/D"
    [ "$stopped" -eq 137 ] || fail "exit status $stopped"
    dead=$seen
    [ -f "$dead/density.csv" ] || fail "SIGKILL left no temporary"
    catch_writing "$CAVSIM" run "$S" --set duration_h=20 --out "$T/D"
    live=$seen
    live_pid=$pid
    run "$CAVSIM" run "$S" --seed 9 --out "$T/D"
    kill -TERM $live_pid
    kill -CONT $live_pid
    wait $live_pid || true
    assert_success
    assert_line "cavsim: $live: note: a temporary of another cavsim command, left as it is (remove it if no command is writing $T/D)"
    assert_equal "${#lines[@]}" 2
    [ ! -e "$dead" ] || fail "the killed run's temporary is still there"
    run cut -d, -f4 "$T/D/summary.csv"
    assert_output "$(printf 'seed\n9')"
    run ls -A "$T"
    assert_output "$(printf 'D\nstop.err')"
}
