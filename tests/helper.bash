# helper.bash - what the bats tests share: bats-support and bats-assert,
# $CAVSIM and the repository root.  Each test file starts with
#   load helper
# A helper or command that is not found fails the test that calls it
# (bats runs every test with errexit), so no check can be skipped silently.
bats_load_library bats-support
bats_load_library bats-assert

ROOT=$(cd "$BATS_TEST_DIRNAME/.." && pwd)
CAVSIM=${CAVSIM:-$ROOT/build/cavsim}
PYTHON=${PYTHON:-/usr/bin/python3}
cd "$ROOT"

# A scratch directory per test, removed by bats afterwards; F is the one
# the tests of a file share (what setup_file makes for them).
T=$BATS_TEST_TMPDIR
F=${BATS_FILE_TMPDIR:-$T}

# record NAME COMMAND...: run COMMAND (in setup_file, where a failing
# command must not stop the rest), keeping its exit status, stdout and
# stderr in $F/NAME.rc, $F/NAME.out, $F/NAME.err for the tests to check.
# A command that is not found records 127, which no check expects.
record() {
    local name=$1 rc=0
    shift
    "$@" > "$F/$name.out" 2> "$F/$name.err" || rc=$?
    echo "$rc" > "$F/$name.rc"
}

# assert_recorded_status NAME CODE: COMMAND of `record NAME` exited CODE
# (its stderr is shown if not).
assert_recorded_status() {
    local got
    got=$(cat "$F/$1.rc")
    [ "$got" = "$2" ] || fail "$1: exit status $got, expected $2; stderr: $(head -c 600 "$F/$1.err")"
}

# assert_one_line FILE [REGEX]: FILE holds exactly one line (matching REGEX).
assert_one_line() {
    run wc -l < "$1"
    assert_output 1
    if [ $# -ge 2 ]; then
        run cat "$1"
        assert_output --regexp "$2"
    fi
}

# assert_same A B: the two files are byte-identical.
assert_same() {
    cmp "$1" "$2" || fail "$1 and $2 differ"
}

# assert_lines_count FILE N: FILE has N lines.
assert_lines_count() {
    run wc -l < "$1"
    assert_output "$2"
}

# last_byte FILE: the last byte of FILE as od prints it ('\n' for a newline).
last_byte() {
    tail -c 1 "$1" | od -An -c | tr -d ' '
}

# keys FILE: the (G,p_p,p_a,run,case) keys of a sweep file, sorted, with repeats.
keys() {
    tail -n +2 "$1" | cut -d, -f2,3,4,5,7 | sort
}

# nowall FILE: the rows of a sweep file without the last column (wall_s), sorted.
nowall() {
    tail -n +2 "$1" | sed 's/,[^,]*$//' | sort
}

# median: the median of the numbers on stdin (empty lines ignored), or nothing.
median() {
    grep -v '^$' | sort -g | awk '{ v[NR] = $1 }
        END { if (NR % 2) print v[(NR + 1) / 2]; else if (NR) print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}

# near A B: both empty, or numbers within 1e-6.
near() {
    awk -v a="$1" -v b="$2" 'BEGIN { d = a - b; exit !((a == "" && b == "") || (a != "" && b != "" && d < 1e-6 && d > -1e-6)) }'
}

# The sweep of scenarios/short.ini that the cli_*.bats files share.  Its grid
# is G 0.5,1 x p_p 0.1,0.5 x p_a 0.3, 3 runs, 5 cases: 12 jobs, 60 rows.

# short_sweep_keys FILE: the (G,p_p,p_a,run,case) keys that sweep must have,
# written from the grid (not from a run), sorted, to FILE.
short_sweep_keys() {
    for g in 0.5 1; do for pp in 0.1 0.5; do for r in 0 1 2; do
        for c in none predefined adaptive all full; do echo "$g,$pp,0.3,$r,$c"; done
    done; done; done | sort > "$1"
}

# short_sweep NAME FILE: `record NAME` the uninterrupted sweep of short.ini
# (2 workers) into FILE.
short_sweep() {
    record "$1" "$CAVSIM" sweep scenarios/short.ini --jobs 2 --quiet --out "$2"
}

# old_format SWEEP OLD: OLD (with a copy of SWEEP's sidecar) holds the rows of
# sweep file SWEEP in the format before tts_free_veh_h,removable_ratio
# (columns 11, 12) and fuel_kg,co2_kg,fuel_ratio,co2_ratio (18-21).
old_format() {
    cut -d, -f1-10,13-17,22- "$1" > "$2"
    cp "$1.meta" "$2.meta"
}

# builtin_controllers: the built-in controllers' names, in the registry's
# order, as the sources give them (controller_registry.c's list of tables,
# each table's .name in its own file), comma-separated as messages list them:
# so that a test of a list of names need not change when one is added.
builtin_controllers() {
    local names="" t
    for t in $(sed -n '/^static const struct controller_ops \*const builtin\[\] = {/,/^};/p' \
                   src/control/controller_registry.c | grep -o 'controller_[a-z_]*_ops'); do
        names="$names${names:+, }$(grep -h -A1 "^const struct controller_ops $t = {" src/control/*.c |
            sed -n 's/^ *\.name = "\(.*\)",$/\1/p')"
    done
    [ -n "$names" ] || fail "builtin_controllers: no names found in src/control"
    echo "$names"
}
