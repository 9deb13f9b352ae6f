# sweep_controller.bats - the controller dimension of a sweep
# (sweep.controller) and the controller jad from the command line: the
# controller column only when the key is given, case none run once per draw
# across controllers, resume and merge, summarize's blocks per controller,
# and --against a controller on a hand-made file with paired differences
# worked out by hand.
load helper

SET="--set sweep.controller=paper,jad"

setup_file() {
    record plain "$CAVSIM" sweep scenarios/short.ini --jobs 1 --quiet --out "$F/plain.csv"
    record both "$CAVSIM" sweep scenarios/short.ini $SET --jobs 1 --quiet --out "$F/both.csv"
}

# rows of a controller-column file without wall_s (column 22), sorted.
rows_nowall() {
    tail -n +2 "$1" | cut -d, -f1-21,23- | sort
}

# rows of a controller-column file of controller $2, without that column
# and wall_s, sorted.
rows_of() {
    tail -n +2 "$1" | awk -F, -v c="$2" '$NF == c' | sed 's/,[^,]*,[^,]*$//' | sort
}

@test "without the key no controller column; with it the last column, and paper's rows are the plain sweep's" {
    assert_recorded_status plain 0
    assert_recorded_status both 0
    run head -1 "$F/plain.csv"
    refute_output --partial controller
    run head -1 "$F/both.csv"
    assert_output "$(head -1 "$F/plain.csv"),controller"
    assert_lines_count "$F/both.csv" 121
    diff <(rows_of "$F/both.csv" paper) <(nowall "$F/plain.csv")
    run grep -c '^controller=paper,jad$' "$F/both.csv.meta"
    assert_output 1
    run grep -c '^controller=' "$F/plain.csv.meta"
    assert_output 0
}

@test "jad's rows differ from paper's, its case none rows are paper's" {
    [ "$(rows_of "$F/both.csv" jad | grep -v ',none,' )" != "$(rows_of "$F/both.csv" paper | grep -v ',none,')" ]
    diff <(rows_of "$F/both.csv" jad | grep ',none,') <(rows_of "$F/both.csv" paper | grep ',none,')
}

@test "case none runs once per draw seed across controllers and grid points (one worker)" {
    # 3 draws x 4 grid points x 2 controllers = 24 none rows; the CTM reuses
    # a draw's none run (wall_s 0) everywhere after its first
    run bash -c "tail -n +2 '$F/both.csv' | awk -F, '\$7 == \"none\"' | wc -l"
    assert_output 24
    run bash -c "tail -n +2 '$F/both.csv' | awk -F, '\$7 == \"none\" && \$22 != \"0.000000\"' | wc -l"
    assert_output 3
}

@test "a cut sweep over controllers resumes to the whole sweep" {
    head -n 31 "$F/both.csv" > "$T/cut.csv"
    cp "$F/both.csv.meta" "$T/cut.csv.meta"
    run "$CAVSIM" sweep scenarios/short.ini $SET --jobs 2 --quiet --out "$T/cut.csv"
    assert_success
    diff <(rows_nowall "$T/cut.csv") <(rows_nowall "$F/both.csv")
    run "$CAVSIM" sweep scenarios/short.ini $SET --jobs 2 --out "$T/cut.csv"
    assert_success
    assert_output --partial "0 run now"
}

@test "resuming with another controller list, or without one, is refused and changes nothing" {
    cp "$F/both.csv" "$T/b.csv"
    cp "$F/both.csv.meta" "$T/b.csv.meta"
    run "$CAVSIM" sweep scenarios/short.ini --set sweep.controller=jad,paper --quiet --out "$T/b.csv"
    assert_failure
    assert_output --partial "refusing to mix sweeps"
    run "$CAVSIM" sweep scenarios/short.ini --quiet --out "$T/b.csv"
    assert_failure
    assert_same "$T/b.csv" "$F/both.csv"
    assert_same "$T/b.csv.meta" "$F/both.csv.meta"
}

@test "a controller the plant cannot run is refused before any file, and a resumed file is unchanged" {
    # pi_sat needs gaps, which the CTM has not: nothing made, not even paper's rows
    run "$CAVSIM" sweep scenarios/short.ini --set sweep.controller=paper,pi_sat --jobs 1 \
        --out "$T/new.csv"
    assert_failure 2
    assert_output "cavsim: controller: 'pi_sat' acts from each actuator's gap and its leader's speed, and this plant has neither (the CTM has cell densities, no gaps): use the SUMO plant"
    run compgen -G "$T/new.csv*"
    assert_failure
    # a variant of it too, and an existing sweep's file and sidecar stay byte-identical
    head -n 31 "$F/both.csv" > "$T/cut.csv"
    cp "$F/both.csv.meta" "$T/cut.csv.meta"
    cp "$T/cut.csv" "$T/cut.before"
    run "$CAVSIM" sweep scenarios/short.ini --set 'sweep.controller=paper,followerstopper+u_min_kmh=10' \
        --jobs 1 --out "$T/cut.csv"
    assert_failure 2
    assert_output --partial "'followerstopper' acts from each actuator's gap"
    assert_same "$T/cut.csv" "$T/cut.before"
    assert_same "$T/cut.csv.meta" "$F/both.csv.meta"
    [ ! -e "$T/cut.csv.lock" ]
    # compare runs the CTM first: refused before it, no directory
    run "$CAVSIM" compare scenarios/short.ini --controller followerstopper --out "$T/cmp"
    assert_failure 2
    assert_output --partial "'followerstopper' acts from each actuator's gap"
    [ ! -e "$T/cmp" ]
}

@test "shards over controllers merge to the uninterrupted sweep" {
    for k in 1 2; do
        "$CAVSIM" sweep scenarios/short.ini $SET --quiet --shard $k/2 --out "$T/s$k.csv"
    done
    "$CAVSIM" merge "$T/m.csv" "$T/s1.csv" "$T/s2.csv"
    diff <(rows_nowall "$T/m.csv") <(rows_nowall "$F/both.csv")
    run head -1 "$T/m.csv"
    assert_output "$(head -1 "$F/both.csv")"
}

@test "a merge refuses a shard of a sweep without the controller list" {
    "$CAVSIM" sweep scenarios/short.ini $SET --quiet --shard 1/2 --out "$T/s1.csv"
    "$CAVSIM" sweep scenarios/short.ini --quiet --shard 2/2 --out "$T/s2.csv"
    run "$CAVSIM" merge "$T/m.csv" "$T/s1.csv" "$T/s2.csv"
    assert_failure
    assert_output --partial "refusing to mix sweeps"
    [ ! -e "$T/m.csv" ]
}

@test "summarize gives a block per controller, and --csv a controller column" {
    run "$CAVSIM" summarize "$F/both.csv"
    assert_success
    assert_output --partial "controller jad: plant ctm, p_a = 0.3: median delay ratio"
    assert_output --partial "controller paper: plant ctm, p_a = 0.3: median delay ratio"
    "$CAVSIM" summarize --csv "$F/both.csv" > "$T/s.csv"
    "$CAVSIM" summarize --csv "$F/plain.csv" > "$T/p.csv"
    run head -1 "$T/s.csv"
    assert_output "$(head -1 "$T/p.csv"),controller"
    assert_lines_count "$T/s.csv" 41
    # paper's groups are the plain sweep's, to the last digit
    diff <(tail -n +2 "$T/s.csv" | grep ',paper$' | sed 's/,paper$//') <(tail -n +2 "$T/p.csv")
    run "$CAVSIM" summarize "$F/plain.csv"
    refute_output --partial "controller "
}

# A hand-made sweep file: G 0.5, p_p 0.1, p_a 0.3, runs 0-3, cases none and
# adaptive, controllers paper and jad.  TTS of adaptive: jad 100, 101, 102,
# 103; paper 99, 103, 101.5, 100; delay ratio (TTS - 90) / 20; none 110.
hand_file() {
    local h
    h=$(head -1 "$F/both.csv")
    {
        echo "$h"
        local jad=(100 101 102 103) paper=(99 103 101.5 100)
        for r in 0 1 2 3; do
            for c in paper jad; do
                echo "ctm,0.5,0.1,0.3,$r,$((11 + r)),none,110,90,1,95,1,0,1,1,1,0,,,,,0.1,$c"
                if [ $c = paper ]; then t=${paper[$r]}; else t=${jad[$r]}; fi
                d=$(awk -v t="$t" 'BEGIN { printf "%.10g", (t - 90) / 20 }')
                echo "ctm,0.5,0.1,0.3,$r,$((11 + r)),adaptive,$t,90,$d,95,0.5,10,1,1,1,0,,,,,0.1,$c"
            done
        done
    } > "$1"
}

@test "--against jad pairs draw by draw: differences, beaten share and Wilcoxon by hand" {
    hand_file "$T/h.csv"
    run "$CAVSIM" summarize --csv --against jad "$T/h.csv"
    assert_success
    local csv=$output
    [ "$(echo "$csv" | wc -l)" = 2 ]
    # paper - jad per run: -1, +2, -0.5, -3: median -0.75; TTS below jad's in
    # runs 0, 2, 3: 0.75; |d| ranks 2, 3, 1, 4, the positive one's V = 3;
    # exact two-sided p = 2 P(V <= 3) = 2 * 5/16 = 0.625 (R: wilcox.test(
    # c(-1, 2, -0.5, -3)) gives V = 3, p-value = 0.625); delay ratio
    # differences are those / 20: median -0.0375
    "$PYTHON" - "$csv" <<'PY'
import csv, io, sys
rows = list(csv.DictReader(io.StringIO(sys.argv[1])))
assert len(rows) == 1, rows
r = rows[0]
assert (r["case"], r["against"], r["controller"]) == ("adaptive", "jad", "paper"), r
assert float(r["median_tts_diff_veh_h"]) == -0.75, r
assert abs(float(r["median_delay_ratio_diff"]) + 0.0375) < 1e-9, r
assert r["tts_pairs"] == "4" and r["delay_pairs"] == "4", r
assert float(r["beaten_share"]) == 0.75, r
assert (r["wilcoxon_n"], r["wilcoxon_v"], r["wilcoxon_method"]) == ("4", "3", "exact"), r
assert float(r["wilcoxon_p"]) == 0.625, r
PY
    run "$CAVSIM" summarize --against jad "$T/h.csv"
    assert_success
    assert_output --partial "controller paper: plant ctm, p_a = 0.3: each case C against controller jad"
    assert_output --regexp "0.5 +0.1 adaptive +\| -0.038 .* \| -0.75 .*\(4\) +\|  +75% \| 0.625 exact"
}

@test "--against a case pairs within each controller; a bad name exits 2" {
    hand_file "$T/h.csv"
    run "$CAVSIM" summarize --csv --against none "$T/h.csv"
    assert_success
    # adaptive - none: jad -10, -9, -8, -7 (median -8.5); paper -11, -7, -8.5, -10 (-9.25)
    echo "$output" | grep -q '^ctm,0.5,0.1,0.3,adaptive,none,4,.*,4,-8.5,.*,jad$'
    echo "$output" | grep -q '^ctm,0.5,0.1,0.3,adaptive,none,4,.*,4,-9.25,.*,paper$'
    run "$CAVSIM" summarize --against nosuch "$T/h.csv"
    assert_failure 2
    assert_output --partial "--against: not a case: nosuch, nor a controller"
    run "$CAVSIM" summarize --against jad "$F/plain.csv"
    assert_failure 2
    assert_output --partial "no controller column"
}

@test "--controller jad runs, and differs from paper; its keys go to params.ini and load again" {
    "$CAVSIM" run scenarios/short.ini --case full --seed 2 --out "$T/p" >/dev/null
    "$CAVSIM" run scenarios/short.ini --case full --seed 2 --controller jad \
        --set jad_u_min_kmh=12 --set jad_replan_s=36 --out "$T/j" >/dev/null
    ! cmp -s "$T/p/cavs.csv" "$T/j/cavs.csv"
    grep -q '^jad_u_min_kmh = 12$' "$T/j/params.ini"
    grep -q '^jad_replan_s = 36$' "$T/j/params.ini"
    ! grep -q '^jad_' "$T/p/params.ini"
    "$CAVSIM" run "$T/j/params.ini" --out "$T/j2" >/dev/null
    assert_same "$T/j/cavs.csv" "$T/j2/cavs.csv"
}
