#!/usr/bin/env bats
# mutants.bats - the mutation check's script (tests/mutants/run.py, make
# mutants) on a two-line fixture, with a "build" and a "test" of its own:
# each verdict (killed and by what, survived, not applicable when the text
# is missing or not unique, stillborn when the build fails), the score and
# the exit status; the fixture byte-identical after each of them, after a
# SIGINT or SIGTERM in the middle of a mutant's test (the test stopped
# too), and, after a SIGKILL, at the start of the next run.
load helper

RUN="$ROOT/tests/mutants/run.py"

setup() {
    mkdir -p "$T/fx"
    printf 'int f(int x) { return x + 1; }\nint g(int x) { return x * 2; }\n' > "$T/fx/two.c"
    cp "$T/fx/two.c" "$T/two.orig"
    cat > "$T/list.txt" << 'LIST'
# the fixture's mutants
two.c: x + 1 => x - 1
two.c: x * 2 => x * 3
two.c: x / 7 => x / 8
*.c: return => return 0 +
two.c: x + 1; => BROKEN
LIST
    # the test sees only the first line; the build refuses BROKEN
    BUILD='! grep -q BROKEN two.c'
    TEST='grep -q "x + 1" two.c || { echo "killer: the first line'"'"'s check"; exit 1; }'
}

# mutants ARGS: the script on the fixture (exec: a `mutants ... &` is the
# script's own process, which the tests signal).
mutants() {
    exec "$PYTHON" "$RUN" --root "$T/fx" --state "$T/state" "$@"
}

@test "each verdict, the score and the exit status; the fixture restored" {
    run mutants --build "$BUILD" --test "$TEST" "$T/list.txt"
    assert_failure 1
    assert_line --index 0 --partial "the tree builds and its tests pass"
    assert_line --regexp "^\[ 1/5\] killed +two.c:2: \`x \+ 1\` -> \`x - 1\` by the first line's check"
    assert_line --regexp "^\[ 2/5\] survived +two.c:3: \`x \* 2\` -> \`x \* 3\`"
    assert_line --regexp "^\[ 3/5\] n/a +two.c:4: .*\(not found\)$"
    assert_line --regexp "^\[ 4/5\] n/a +\*.c:5: .*\(found 2 times\)$"
    assert_line --regexp "^\[ 5/5\] stillborn +two.c:6: .*\(does not build\)"
    assert_line "mutants: score 1/2 killed (50 %); 1 survived, 2 not applicable, 1 did not build"
    assert_same "$T/fx/two.c" "$T/two.orig"
    [ ! -e "$T/state/original" ] && [ ! -e "$T/state/path" ]
}

@test "no survivor: exit 0; a bad list line or a failing baseline: exit 2, nothing changed" {
    printf 'two.c: x + 1 => x - 1\n' > "$T/one.txt"
    run mutants --build "$BUILD" --test "$TEST" "$T/one.txt"
    assert_success
    assert_line "mutants: score 1/1 killed (100 %); 0 survived, 0 not applicable, 0 did not build"
    printf 'two.c: x + 1 -> x - 1\n' > "$T/bad.txt"
    run mutants --build "$BUILD" --test "$TEST" "$T/bad.txt"
    assert_failure 2
    assert_output --partial "bad.txt:1: not 'PATH: TEXT => REPLACEMENT'"
    run mutants --build "$BUILD" --test 'exit 1' "$T/one.txt"
    assert_failure 2
    assert_output --partial "fails before any mutant"
    assert_same "$T/fx/two.c" "$T/two.orig"
}

# interrupt SIG: a test that sleeps while the mutant is in place gets SIG
# sent to the script, which stops the test and restores the file.
interrupt() {
    printf 'two.c: x + 1 => x - 1\n' > "$T/one.txt"
    (mutants --build true --test \
        'if grep -q "x - 1" two.c; then echo $$ > ../sleeper; exec sleep 60; fi' \
        "$T/one.txt" > "$T/out" 2>&1) &
    local pid=$! i
    for i in $(seq 100); do [ -s "$T/sleeper" ] && break; sleep 0.1; done
    [ -s "$T/sleeper" ] || fail "the mutant's test never started"
    run grep -c "x - 1" "$T/fx/two.c"
    assert_output 1 # the mutant is in place
    kill "-$1" "$pid"
    local rc=0
    wait "$pid" || rc=$?
    [ "$rc" = 130 ] || fail "exit status $rc: $(cat "$T/out")"
    run cat "$T/out"
    assert_line "mutants: interrupted ($2); two.c restored"
    assert_same "$T/fx/two.c" "$T/two.orig"
    ! kill -0 "$(cat "$T/sleeper")" 2> /dev/null || fail "the test was left running"
}

@test "SIGINT during a mutant's test: the test stopped, the file restored" {
    interrupt INT SIGINT
}

@test "SIGTERM during a mutant's test: the test stopped, the file restored" {
    interrupt TERM SIGTERM
}

@test "after a SIGKILL the next run restores the file first" {
    printf 'two.c: x + 1 => x - 1\n' > "$T/one.txt"
    (mutants --build true --test \
        'if grep -q "x - 1" two.c; then echo $$ > ../sleeper; exec sleep 60; fi' \
        "$T/one.txt" > /dev/null 2>&1) &
    local pid=$! i
    for i in $(seq 100); do [ -s "$T/sleeper" ] && break; sleep 0.1; done
    kill -KILL "$pid"
    wait "$pid" || true
    kill "$(cat "$T/sleeper")" # the test of the killed run, in its own session
    run grep -c "x - 1" "$T/fx/two.c"
    assert_output 1 # SIGKILL cannot be caught: the mutant is still there
    run mutants --build "$BUILD" --test "$TEST" "$T/one.txt"
    assert_success
    assert_line --index 0 "mutants: two.c restored from an interrupted run"
    assert_same "$T/fx/two.c" "$T/two.orig"
}
