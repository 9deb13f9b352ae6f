# controller.bats - the controller as a choice from the command line:
# --controller paper (the default) changes no output but the record of the
# command line, and an unknown controller is refused with one line that
# names the key and the known controllers, before anything is written.
load helper

# summary.csv's header and row as name=value lines, without wall_s (timing)
# and overrides (the record of the command line, which differs by
# construction).
summary_but_timing() {
    "$PYTHON" -c 'import csv,sys
r = next(csv.DictReader(open(sys.argv[1])))
for k in ("overrides", "wall_s"): r.pop(k)
print("\n".join(f"{k}={v}" for k, v in r.items()))' "$1"
}

# A sweep's rows without wall_s.
rows_but_timing() {
    "$PYTHON" -c 'import csv,sys
for r in csv.DictReader(open(sys.argv[1])):
    r.pop("wall_s")
    print(",".join(r.values()))' "$1"
}

@test "--controller paper gives the outputs of a run without it" {
    "$CAVSIM" run scenarios/short.ini --case adaptive --seed 4 --out "$T/plain" >/dev/null
    "$CAVSIM" run scenarios/short.ini --case adaptive --seed 4 --controller paper \
        --out "$T/paper" >/dev/null
    for f in density.csv estimate.csv cavs.csv waves.csv; do
        assert_same "$T/plain/$f" "$T/paper/$f"
    done
    diff <(summary_but_timing "$T/plain/summary.csv") <(summary_but_timing "$T/paper/summary.csv")
    # the summary's only other difference is the record of --controller
    run "$PYTHON" -c 'import csv,sys; print(next(csv.DictReader(open(sys.argv[1])))["overrides"])' \
        "$T/paper/summary.csv"
    assert_output "seed=4;controller=paper"
    # params.ini: at its default the key is not written, as before it existed
    run grep -c 'controller' "$T/plain/params.ini"
    assert_output 0
    diff <(grep -v '^; overrides' "$T/plain/params.ini") \
        <(grep -v '^; overrides' "$T/paper/params.ini")
}

@test "--controller in a sweep gives the rows of a sweep without it" {
    "$CAVSIM" sweep scenarios/short.ini --runs 1 --jobs 1 --quiet --out "$T/plain.csv"
    "$CAVSIM" sweep scenarios/short.ini --runs 1 --jobs 1 --quiet --controller paper \
        --out "$T/paper.csv"
    diff <(rows_but_timing "$T/plain.csv") <(rows_but_timing "$T/paper.csv")
    # the sweep's own columns: no controller column without sweep.controller
    run head -1 "$T/paper.csv"
    refute_output --partial controller
    [ "$(wc -l < "$T/paper.csv")" -eq 21 ] # a header, 1 run x 2 G x 2 p_p x 5 cases
}

@test "--controller nosuch exits 2 with one line naming the key and the known names" {
    run "$CAVSIM" run scenarios/short.ini --case all --controller nosuch --out "$T/bad"
    assert_failure 2
    assert_output "cavsim: --set: controller: unknown controller 'nosuch' (known: $(builtin_controllers))"
    [ ! -e "$T/bad" ]
}

@test "controller = nosuch in a scenario file is refused on its line" {
    cp scenarios/short.ini "$T/s.ini"
    printf '[control]\ncontroller = nosuch\n' >> "$T/s.ini"
    line=$(grep -n '^controller = nosuch' "$T/s.ini" | cut -d: -f1)
    run "$CAVSIM" run "$T/s.ini" --out "$T/bad"
    assert_failure 2
    assert_output "cavsim: $T/s.ini:$line: controller: unknown controller 'nosuch' (known: $(builtin_controllers))"
    [ ! -e "$T/bad" ]
}
