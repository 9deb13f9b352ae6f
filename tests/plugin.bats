# plugin.bats - a controller added from one file: the fixture plug-in
# tests/plugins/hold.c (build/tests/plugins/hold.so, "hold every actuator at
# hold_kmh"), loaded by `cavsim --plugin`, is a controller like the built-in
# ones: its key in --keys, its values checked with file and line, its runs,
# its variants in a sweep; without --plugin it does not exist.
load helper

HOLD=${BUILD:-build}/tests/plugins/hold.so
S=scenarios/short.ini

# The actuators' rows of cavs.csv $1 after each one's first row, as
# "u_kmh v_kmh" (at its first row a CAV that has just entered moves at the
# entry cell's speed, before any command reached it).
actuator_rows() {
    "$PYTHON" -c 'import csv,sys
seen = set()
for r in csv.DictReader(open(sys.argv[1])):
    if r["type"] != "actuator":
        continue
    if r["id"] in seen:
        print(r["u_kmh"], r["v_kmh"])
    seen.add(r["id"])' "$1"
}

@test "its key is listed by --keys, its name by the help, only once it is loaded" {
    [ -f "$HOLD" ]
    run "$CAVSIM" --plugin "$HOLD" run --keys
    assert_success
    assert_line --regexp '^\[hold\] +hold_kmh +50 +\(0, 250\] +hold: the speed every actuator is held at'
    assert_line --regexp "^\[control\] +controller +paper +$(builtin_controllers), hold "
    run "$CAVSIM" --plugin "$HOLD" run --help
    assert_output --partial "of $(builtin_controllers), hold (default paper;"
    run "$CAVSIM" run --keys
    refute_output --partial 'hold_kmh'
    run "$CAVSIM" run "$S" --set controller=hold --out "$T/o"
    assert_failure 2
    assert_output --partial "unknown controller 'hold' (known: $(builtin_controllers))"
}

@test "a bad value of its key is refused naming the file and line, nothing written" {
    printf '[control]\ncontroller = hold\n\n[hold]\nhold_kmh = -1\n' > "$T/bad.ini"
    run "$CAVSIM" --plugin "$HOLD" run "$T/bad.ini" --out "$T/o"
    assert_failure 2
    assert_output "cavsim: $T/bad.ini:5: hold_kmh: hold_kmh (-1) must be in (0, 250]"
    [ ! -e "$T/o" ]
    # its own check (a hold at V commands no one), with where it was set
    printf '[control]\ncontroller = hold\n\n[hold]\nhold_kmh = 100\n' > "$T/v.ini"
    run "$CAVSIM" --plugin "$HOLD" run "$T/v.ini" --out "$T/o"
    assert_failure 2
    assert_output "cavsim: $T/v.ini:5: hold_kmh: hold_kmh (100) must be below v_kmh (100) (set: hold_kmh: $T/v.ini:5)"
    [ ! -e "$T/o" ]
    run "$CAVSIM" --plugin "$HOLD" run "$S" --set hold_kmh=abc --out "$T/o"
    assert_failure 2
    assert_output "cavsim: --set: hold_kmh: not a number: 'abc'"
}

@test "a run holds every actuator at hold_kmh: on a free road exactly, in jams at most" {
    # no waves: the CTM lets a CAV drive at V = 100, so the command 30 binds
    run "$CAVSIM" --plugin "$HOLD" run "$S" --set controller=hold --set hold_kmh=30 \
        --set waves_min=0 --set waves_max=0 --case full --seed 3 --out "$T/free"
    assert_success
    actuator_rows "$T/free/cavs.csv" > "$T/free.rows"
    [ "$(wc -l < "$T/free.rows")" -gt 100 ]
    run grep -cv '^30 30$' "$T/free.rows"
    assert_output 0
    # params.ini records the key (not at its default) in its own section
    grep -Fxq '[hold]' "$T/free/params.ini"
    grep -Fxq 'hold_kmh = 30' "$T/free/params.ini"
    # with waves: commanded 60 always, never faster, slower where a jam is
    run "$CAVSIM" --plugin "$HOLD" run "$S" --set controller=hold --set hold_kmh=60 \
        --case full --seed 3 --out "$T/jam"
    assert_success
    actuator_rows "$T/jam/cavs.csv" > "$T/jam.rows"
    [ "$(wc -l < "$T/jam.rows")" -gt 100 ]
    run grep -cv '^60 ' "$T/jam.rows"
    assert_output 0
    run "$PYTHON" -c 'import sys
v = [float(l.split()[1]) for l in open(sys.argv[1])]
print(max(v) <= 60 + 1e-9, min(v) < 60)' "$T/jam.rows"
    assert_output "True True"
    # params.ini of that run redoes it, with the plug-in loaded
    run "$CAVSIM" --plugin "$HOLD" run "$T/jam/params.ini" --case full --out "$T/again"
    assert_success
    cmp "$T/jam/cavs.csv" "$T/again/cavs.csv"
}

@test "its variants vary its key in a sweep; the default spelt out is the same arm" {
    run "$CAVSIM" --plugin "$HOLD" sweep "$S" --runs 2 --jobs 1 --quiet --set sweep.gap_km=1 \
        --set sweep.p_probe=0.1 --set cases=none,full \
        --set sweep.controller=hold,hold+hold_kmh=30 --out "$T/s.csv"
    assert_success
    run "$PYTHON" -c 'import csv,sys
rows = list(csv.DictReader(open(sys.argv[1])))
print(sorted({r["controller"] for r in rows}), len(rows))' "$T/s.csv"
    assert_output "['hold', 'hold+hold_kmh=30'] 8"
    # the variant's rows are those of a run given hold_kmh=30 by --set
    seed=$("$PYTHON" -c 'import csv,sys
print([r for r in csv.DictReader(open(sys.argv[1])) if r["controller"] == "hold+hold_kmh=30"][0]["seed"])' "$T/s.csv")
    run "$CAVSIM" --plugin "$HOLD" run "$S" --set controller=hold --set hold_kmh=30 --G 1 \
        --pp 0.1 --case full --seed "$seed" --out "$T/r"
    assert_success
    tts=$("$PYTHON" -c 'import csv,sys
print([r for r in csv.DictReader(open(sys.argv[1])) if r["controller"] == "hold+hold_kmh=30" and r["case"] == "full" and r["seed"] == sys.argv[2]][0]["tts_veh_h"])' "$T/s.csv" "$seed")
    grep -q ",$tts," "$T/r/summary.csv"
    # hold_kmh=50 is its default: the same arm as hold, refused
    run "$CAVSIM" --plugin "$HOLD" sweep "$S" --runs 1 --set sweep.controller=hold,hold+hold_kmh=50 \
        --out "$T/d.csv"
    assert_failure 2
    assert_output --partial "variants 'hold' and 'hold+hold_kmh=50' are the same arm"
    [ ! -e "$T/d.csv" ]
    # another controller's key is no setting of its variants
    run "$CAVSIM" --plugin "$HOLD" sweep "$S" --runs 1 --set sweep.controller=paper+hold_kmh=30 \
        --out "$T/d.csv"
    assert_failure 2
    assert_output --partial "'hold_kmh' is not a key of [control] or of [paper]"
}

@test "--plugin refuses what is no plug-in, in one line" {
    run "$CAVSIM" --plugin "$T/none.so" run --keys
    assert_failure 2
    assert_output --regexp "^cavsim: --plugin: $T/none.so: cannot load: "
    run "$CAVSIM" --plugin "$ROOT/${BUILD:-build}/libcavsim.so" run --keys
    assert_failure 2
    assert_output "cavsim: --plugin: $ROOT/${BUILD:-build}/libcavsim.so: no function cavsim_plugin_init"
    run "$CAVSIM" --plugin
    assert_failure 2
    assert_output "cavsim: --plugin: expected a shared object (--plugin FILE.so)"
    # loaded twice: its name is taken
    run "$CAVSIM" --plugin "$HOLD" --plugin "$HOLD" run --keys
    assert_failure 2
    assert_output --partial "a controller named 'hold' is already registered"
}
