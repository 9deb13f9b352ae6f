# sweep_variants.bats - controller variants in a sweep's controller list
# (sweep.controller = paper, paper+reserve_below=2): a variant's rows are
# those of a sweep with the same settings given by --set, the variant's text
# is its controller column, bad variants are refused in one line before
# anything is written, and on SUMO the controllers of a draw share its
# uncontrolled runs (case none commands no one) with the rows of separate
# sweeps.
load helper

VARIANT="paper+reserve_below=2+skip_saturated=1"
GRID="--runs 6 --set sweep.gap_km=1.5 --set sweep.p_probe=0.1"
SUMO_GRID="--plant sumo --runs 2 --set duration_h=0.15 --set wave_start_max_h=0.1 \
    --set sweep.gap_km=0.5 --set sweep.p_probe=0.1 --set cases=none,adaptive --jobs 2 --quiet"

setup_file() {
    record variants "$CAVSIM" sweep scenarios/paper.ini $GRID --jobs 2 --quiet \
        --set "sweep.controller=paper,$VARIANT" --out "$F/variants.csv"
    record settings "$CAVSIM" sweep scenarios/paper.ini $GRID --jobs 2 --quiet \
        --set reserve_below=2 --set skip_saturated=1 --out "$F/settings.csv"
}

# rows of sweep file $1 whose controller column is $2 (or all rows of a file
# without that column, $2 empty), without wall_s and controller, sorted.
rows_of() {
    "$PYTHON" -c 'import csv,sys
for r in csv.DictReader(open(sys.argv[1])):
    if r.pop("controller", sys.argv[2]) == sys.argv[2]:
        r.pop("wall_s")
        print(",".join(r.values()))' "$1" "$2" | sort
}

@test "a variant's rows are the rows of a sweep given its settings by --set" {
    assert_recorded_status variants 0
    assert_recorded_status settings 0
    run rows_of "$F/variants.csv" "$VARIANT"
    assert_equal "${#lines[@]}" 30 # 6 draws x 5 cases
    diff <(rows_of "$F/variants.csv" "$VARIANT") <(rows_of "$F/settings.csv" "")
    # and the settings change control: paper's rows are not the variant's
    [ "$(rows_of "$F/variants.csv" paper | grep -v ',none,')" != \
      "$(rows_of "$F/variants.csv" "$VARIANT" | grep -v ',none,')" ]
    run grep -c "^controller=paper,$VARIANT\$" "$F/variants.csv.meta"
    assert_output 1
}

@test "summarize --against a variant pairs with its rows" {
    run "$CAVSIM" summarize "$F/variants.csv" --csv --against "$VARIANT"
    assert_success
    assert_line --index 0 --partial ",against,"
    # one row per case of paper other than none: 4
    run bash -c "\"$CAVSIM\" summarize '$F/variants.csv' --csv --against '$VARIANT' | tail -n +2 | wc -l"
    assert_output 4
}

@test "a cut sweep of variants resumes to the whole sweep" {
    head -n 25 "$F/variants.csv" > "$T/cut.csv"
    cp "$F/variants.csv.meta" "$T/cut.csv.meta"
    run "$CAVSIM" sweep scenarios/paper.ini $GRID --jobs 2 --quiet \
        --set "sweep.controller=paper,$VARIANT" --out "$T/cut.csv"
    assert_success
    diff <(rows_of "$T/cut.csv" "$VARIANT") <(rows_of "$F/variants.csv" "$VARIANT")
    diff <(rows_of "$T/cut.csv" paper) <(rows_of "$F/variants.csv" paper)
}

@test "bad variants are refused in one line naming sweep.controller, nothing written" {
    for v in 'paper+gap_km=1:not a key of \[control\]' \
             'paper+controller=jad:not a key of \[control\]' \
             'paper+nosuch=1:not a key of \[control\]' \
             'paper+fs_u_ms=5:not a key of \[control\] or of \[paper\]' \
             'paper+reserve_below=-1:reserve_below \(-1\) must be >= 0' \
             'paper+reserve_below:unknown controller' \
             'nosuch+reserve_below=1:unknown controller'; do
        run "$CAVSIM" sweep scenarios/paper.ini --runs 2 --set "sweep.controller=paper,${v%%:*}" \
            --out "$T/bad.csv"
        assert_failure 2
        assert_equal "${#lines[@]}" 1
        assert_output --regexp "^cavsim: --set: sweep.controller: .*${v#*:}"
        [ ! -e "$T/bad.csv" ] && [ ! -e "$T/bad.csv.meta" ]
    done
}

@test "a key set twice in a variant is refused, not the last one taken" {
    run "$CAVSIM" sweep scenarios/paper.ini --runs 2 \
        --set "sweep.controller=paper+reserve_below=2+reserve_below=3" --out "$T/twice.csv"
    assert_failure 2
    assert_output "cavsim: --set: sweep.controller: variant 'paper+reserve_below=2+reserve_below=3': 'reserve_below' set twice (set: sweep.controller: --set)"
    [ ! -e "$T/twice.csv" ]
}

@test "variants are compared by their resolved values: one arm listed twice is refused" {
    for pair in 'paper,paper+reserve_below=0' \
                'paper+reserve_below=2,paper+reserve_below=2.0' \
                'jad,jad+jad_u_min_kmh=10' \
                'paper+reserve_below=2+skip_saturated=1,paper+skip_saturated=1+reserve_below=2'; do
        run "$CAVSIM" sweep scenarios/paper.ini --runs 2 --set "sweep.controller=$pair" \
            --out "$T/dup.csv"
        assert_failure 2
        assert_equal "${#lines[@]}" 1
        assert_output "cavsim: --set: sweep.controller: variants '${pair%%,*}' and '${pair#*,}' are the same arm (every parameter equal): list it once (set: sweep.controller: --set)"
        [ ! -e "$T/dup.csv" ] && [ ! -e "$T/dup.csv.meta" ]
    done
    # a scenario that sets the key makes the default spelt out another arm
    printf '[control]\nreserve_below = 2\n' > "$T/r2.ini"
    run "$CAVSIM" sweep "$T/r2.ini" --runs 1 --jobs 1 --quiet --set sweep.gap_km=1 \
        --set sweep.p_probe=0.1 --set cases=none --set "sweep.controller=paper,paper+reserve_below=0" \
        --out "$T/two.csv"
    assert_success
}

@test "a controller's own keys vary in a variant (jad+jad_u_min_kmh=30), as --set gives them" {
    run "$CAVSIM" sweep scenarios/paper.ini --runs 2 --jobs 1 --quiet --set sweep.gap_km=1.5 \
        --set sweep.p_probe=0.1 --set cases=none,full --set "sweep.controller=jad+jad_u_min_kmh=30" \
        --out "$T/v.csv"
    assert_success
    run "$CAVSIM" sweep scenarios/paper.ini --runs 2 --jobs 1 --quiet --set sweep.gap_km=1.5 \
        --set sweep.p_probe=0.1 --set cases=none,full --set controller=jad \
        --set jad_u_min_kmh=30 --out "$T/s.csv"
    assert_success
    diff <(rows_of "$T/v.csv" "jad+jad_u_min_kmh=30") <(rows_of "$T/s.csv" "")
    # and its value is checked as the key's own
    run "$CAVSIM" sweep scenarios/paper.ini --runs 2 --set "sweep.controller=jad+jad_u_min_kmh=0" \
        --out "$T/bad.csv"
    assert_failure 2
    assert_output --partial "jad_u_min_kmh (0) must be > 0"
}

@test "a bad variant in a file names the file and its line" {
    printf '[sweep]\nruns = 2\ncontroller = paper, paper+release_meter_s=-5\n' > "$T/s.ini"
    run "$CAVSIM" sweep "$T/s.ini" --out "$T/bad.csv"
    assert_failure 2
    assert_output --regexp "^cavsim: $T/s.ini:3: sweep.controller: variant 'paper\+release_meter_s=-5'"
    [ ! -e "$T/bad.csv" ]
}

@test "SUMO: the controllers of a draw share its case none, rows as separate sweeps give" {
    run "$CAVSIM" sweep scenarios/sumo_fit.ini $SUMO_GRID \
        --set "sweep.controller=paper,jad,paper+reserve_below=2" --out "$T/all.csv"
    assert_success
    run "$CAVSIM" sweep scenarios/sumo_fit.ini $SUMO_GRID --set controller=jad --out "$T/jad.csv"
    assert_success
    # jad's rows, case none included, are those of jad alone
    diff <(rows_of "$T/all.csv" jad) <(rows_of "$T/jad.csv" "")
    # case none: one run per draw (wall_s > 0), the other two controllers reuse it
    run bash -c "tail -n +2 '$T/all.csv' | awk -F, '\$7 == \"none\"' | wc -l"
    assert_output 6
    run bash -c "tail -n +2 '$T/all.csv' | awk -F, '\$7 == \"none\" && \$22 != \"0.000000\"' | wc -l"
    assert_output 2
    # and the none rows of a draw are the same for every controller
    run bash -c "tail -n +2 '$T/all.csv' | awk -F, '\$7 == \"none\"' | cut -d, -f1-21 | sort -u | wc -l"
    assert_output 2
}

@test "SUMO: a controller that shows signs runs its own case none (its network is another)" {
    run "$CAVSIM" sweep scenarios/sumo_fit.ini $SUMO_GRID --set sweep.controller=paper,vsl \
        --out "$T/signs.csv"
    assert_success
    # 2 draws x 2 controllers, each none run (none reused: no wall_s 0)
    run bash -c "tail -n +2 '$T/signs.csv' | awk -F, '\$7 == \"none\" && \$22 != \"0.000000\"' | wc -l"
    assert_output 4
}
