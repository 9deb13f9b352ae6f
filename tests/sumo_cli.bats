#!/usr/bin/env bats
# sumo_cli.bats - the command line around failures and summaries:
#  - a SUMO that dies in the middle of `cavsim run --plant sumo` (TraCI: the
#    sumo process is killed) gives exit 1 and one line naming SUMO, and the
#    rows written before stay, whole;
#  - bad scenarios of every kind exit 2 naming the file (and line) and key
#    (a scenario file that cannot be opened is an I/O failure: exit 1);
#  - summarize's median is the middle of the sorted delay ratios, and of the
#    sorted removable ratios that are defined (computed here with sort and
#    awk from the sweep's own rows);
#  - compare on both plants: compare.csv's removable_ratio is 1 for case none
#    and (tts - tts_free)/(tts_unc - tts_free) for full, from its own rows,
#    with one tts_free per plant.
load helper

setup_file() {
    load helper
    # ---- SUMO killed mid-run: until 20 000 rows (400 steps) are on disk, 60 s at most ----
    "$CAVSIM" run scenarios/paper.ini --plant sumo --sumo-backend traci --case predefined \
        --out "$F/k" > "$F/k.out" 2> "$F/k.err" &
    local pid=$! i=0 n
    while [ $i -lt 600 ]; do
        n=0
        [ -f "$F/k/density.csv" ] && n=$(wc -l < "$F/k/density.csv")
        [ "$n" -gt 20000 ] && break
        sleep 0.1
        i=$((i + 1))
    done
    pgrep -P "$pid" sumo | head -n 1 > "$F/sumo.pid" || true
    [ -s "$F/sumo.pid" ] && kill -9 "$(cat "$F/sumo.pid")"
    local rc=0
    wait "$pid" || rc=$?
    echo $rc > "$F/k.rc"

    # ---- summarize: a small sweep for the median ----
    # (two or three waves over 0.4 h, so that case none's delay passes 1 veh h
    # and the delay ratios are defined: short.ini's one wave costs less)
    record m "$CAVSIM" sweep scenarios/short.ini --runs 5 --set sweep.gap_km=0.5 \
        --set sweep.p_probe=0.1 --set waves_min=2 --set waves_max=3 --set duration_h=0.4 \
        --set wave_start_max_h=0.2 --quiet --out "$F/m.csv"
    record msum "$CAVSIM" summarize "$F/m.csv" --csv

    # ---- compare: both plants ----
    record cmp "$CAVSIM" compare scenarios/sumo_fit.ini --seed 30 --case full --out "$F/cmp"
}

# ---- SUMO killed mid-run ----

@test "a sumo child runs under cavsim" {
    [ -s "$F/sumo.pid" ]
}

@test "killed SUMO: exit 1" {
    run cat "$F/k.rc"
    assert_output 1
}

@test "killed SUMO: one line on stderr" {
    assert_one_line "$F/k.err"
}

@test "killed SUMO: the message names SUMO" {
    run grep SUMO "$F/k.err"
    assert_success
}

@test "killed SUMO: rows written before stay (over 20 000 lines)" {
    [ "$(wc -l < "$F/k/density.csv")" -gt 20000 ]
}

@test "killed SUMO: whole rows, 3 fields each" {
    run awk -F, 'NF != 3 { bad++ } END { print bad + 0 }' "$F/k/density.csv"
    assert_output 0
}

@test "killed SUMO: whole steps of 50 cells" {
    rows=$(wc -l < "$F/k/density.csv")
    [ $(((rows - 1) % 50)) -eq 0 ]
}

@test "killed SUMO: the file ends with a newline" {
    [ "$(last_byte "$F/k/density.csv")" = '\n' ]
}

# ---- bad scenarios: exit 2, one line, file:line: key ----

# expect2 PATTERN FILE [ARGS]: cavsim run exits 2 with one stderr line matching PATTERN.
expect2() {
    local pat=$1
    shift
    run "$CAVSIM" run "$@" --out "$T/x"
    assert_failure 2
    [ "${#lines[@]}" -eq 1 ] || fail "expected one line: $output"
    assert_output --partial "$pat"
}

@test "unknown key" {
    printf '[fd]\nsigma = 40\nsigmaa = 3\n' > "$T/unknown.ini"
    expect2 "unknown.ini:3: sigmaa: unknown key" "$T/unknown.ini"
}

@test "not a number" {
    printf '[fd]\nsigma = forty\n' > "$T/nan.ini"
    expect2 "nan.ini:2: sigma: not a number" "$T/nan.ini"
}

@test "syntax error" {
    printf '[fd\nsigma = 40\n' > "$T/syntax.ini"
    expect2 "syntax.ini:1" "$T/syntax.ini"
}

@test "CFL violated" {
    printf '[road]\nstep_s = 7.2\n' > "$T/cfl.ini"
    expect2 "cfl.ini:2: step_s" "$T/cfl.ini"
}

@test "p_p + p_a > 1" {
    printf '[cavs]\np_probe = 0.8\n' > "$T/sum.ini"
    expect2 "sum.ini:2: p_probe" "$T/sum.ini"
}

@test "missing value" {
    printf '[fd]\nalpha =\n' > "$T/empty.ini"
    expect2 "empty.ini:2: alpha" "$T/empty.ini"
}

@test "missing scenario file: exit 1 (I/O), one line naming it" {
    run "$CAVSIM" run "$T/nosuch.ini" --out "$T/x"
    assert_failure 1
    assert_output "cavsim: $T/nosuch.ini: cannot open: No such file or directory"
}

@test "--set out of range" {
    expect2 "sigma: sigma (130)" scenarios/paper.ini --set sigma=130
}

@test "--set alpha outside [0,1]" {
    expect2 "--set: alpha: alpha (1.5) must be in [0, 1]" scenarios/paper.ini --set alpha=1.5
}

# ---- summarize: the median of the rows ----

@test "small sweep for the median" {
    assert_recorded_status m 0
    assert_lines_count "$F/m.csv" 26 # 1 combination x 5 runs x 5 cases
}

# median_delay CASE: "WANT;N;GOT;N_GOT": the middle of the defined delay
# ratios (an empty one: the waves cost under 1 veh h) and their count, and
# what summarize --csv says (median_delay_ratio, delay_runs: the 15th column).
median_delay() {
    local vals
    vals=$(awk -F, -v c="$1" 'NR > 1 && $7 == c && $10 != "" { print $10 }' "$F/m.csv")
    echo "$(echo "$vals" | median);$(echo "$vals" | grep -c . || true);$(awk -F, -v c="$1" 'NR > 1 && $5 == c { print $7 ";" $15 }' "$F/msum.out")"
}

# median_removable CASE: "WANT;N;GOT;N_GOT": the middle of the defined removable ratios.
median_removable() {
    local vals
    vals=$(awk -F, -v c="$1" 'NR > 1 && $7 == c && $12 != "" { print $12 }' "$F/m.csv")
    echo "$(echo "$vals" | median);$(echo "$vals" | grep -c . || true);$(awk -F, -v c="$1" 'NR > 1 && $5 == c { print $11 ";" $12 }' "$F/msum.out")"
}

@test "median of predefined = middle of its defined delay ratios" {
    assert_recorded_status msum 0
    IFS=';' read -r want n got n_got <<< "$(median_delay predefined)"
    [ "$n" -gt 0 ] || fail "no defined delay ratio: the check would be empty"
    near "$want" "$got" || fail "want '$want', got '$got'"
    [ "$n_got" = "$n" ] || fail "delay_runs $n_got, the rows have $n"
}

@test "median removable ratio of predefined = middle of its defined ones" {
    IFS=';' read -r want n got n_got <<< "$(median_removable predefined)"
    near "$want" "$got" || fail "want '$want', got '$got'"
}

@test "... removable_runs of predefined = its defined ones" {
    IFS=';' read -r want n got n_got <<< "$(median_removable predefined)"
    [ "$n_got" = "$n" ] || fail "removable_runs $n_got, the rows have $n"
}

@test "median of adaptive = middle of its defined delay ratios" {
    assert_recorded_status msum 0
    IFS=';' read -r want n got n_got <<< "$(median_delay adaptive)"
    [ "$n" -gt 0 ] || fail "no defined delay ratio: the check would be empty"
    near "$want" "$got" || fail "want '$want', got '$got'"
    [ "$n_got" = "$n" ] || fail "delay_runs $n_got, the rows have $n"
}

@test "median removable ratio of adaptive = middle of its defined ones" {
    IFS=';' read -r want n got n_got <<< "$(median_removable adaptive)"
    near "$want" "$got" || fail "want '$want', got '$got'"
}

@test "... removable_runs of adaptive = its defined ones" {
    IFS=';' read -r want n got n_got <<< "$(median_removable adaptive)"
    [ "$n_got" = "$n" ] || fail "removable_runs $n_got, the rows have $n"
}

@test "median of all = middle of its defined delay ratios" {
    assert_recorded_status msum 0
    IFS=';' read -r want n got n_got <<< "$(median_delay all)"
    [ "$n" -gt 0 ] || fail "no defined delay ratio: the check would be empty"
    near "$want" "$got" || fail "want '$want', got '$got'"
    [ "$n_got" = "$n" ] || fail "delay_runs $n_got, the rows have $n"
}

@test "median removable ratio of all = middle of its defined ones" {
    IFS=';' read -r want n got n_got <<< "$(median_removable all)"
    near "$want" "$got" || fail "want '$want', got '$got'"
}

@test "... removable_runs of all = its defined ones" {
    IFS=';' read -r want n got n_got <<< "$(median_removable all)"
    [ "$n_got" = "$n" ] || fail "removable_runs $n_got, the rows have $n"
}

@test "median of full = middle of its defined delay ratios" {
    assert_recorded_status msum 0
    IFS=';' read -r want n got n_got <<< "$(median_delay full)"
    [ "$n" -gt 0 ] || fail "no defined delay ratio: the check would be empty"
    near "$want" "$got" || fail "want '$want', got '$got'"
    [ "$n_got" = "$n" ] || fail "delay_runs $n_got, the rows have $n"
}

@test "median removable ratio of full = middle of its defined ones" {
    IFS=';' read -r want n got n_got <<< "$(median_removable full)"
    near "$want" "$got" || fail "want '$want', got '$got'"
}

@test "... removable_runs of full = its defined ones" {
    IFS=';' read -r want n got n_got <<< "$(median_removable full)"
    [ "$n_got" = "$n" ] || fail "removable_runs $n_got, the rows have $n"
}

# ---- compare: both plants, removable ratio from compare.csv's own rows ----

@test "compare --case full exits 0" {
    assert_recorded_status cmp 0
}

@test "compare.csv header" {
    run head -1 "$F/cmp/compare.csv"
    assert_output "plant,case,seed,tts_veh_h,tts_min_veh_h,delay_ratio,tts_free_veh_h,removable_ratio,messages,rmse,fuel_kg,co2_kg,fuel_ratio,co2_ratio"
}

@test "compare.csv: none and full on both plants" {
    assert_lines_count "$F/cmp/compare.csv" 5
}

@test "compare.csv: fuel empty on the CTM, positive on SUMO with ratio 1 for none" {
    run awk -F, 'NR > 1 && $1 == "ctm" && ($11 != "" || $13 != "") { bad++ }
                 NR > 1 && $1 == "sumo" && !($11 > 0 && $12 > $11) { bad++ }
                 NR > 1 && $1 == "sumo" && $2 == "none" && $13 != 1 { bad++ }
                 END { print bad + 0 }' "$F/cmp/compare.csv"
    assert_output 0
}

# compare_removable PLANT: one tts_free for both cases, removable none = 1, full from its row.
compare_removable() {
    awk -F, -v pl="$1" '
        $1 == pl && $2 == "none" { unc = $4; free = $7; rn = $8 }
        $1 == pl && $2 == "full" { tts = $4; free2 = $7; rf = $8 }
        END {
            if (free == "" || free != free2) exit 1
            if (unc - free < 1) exit !(rn == "" && rf == "")
            d = rf - (tts - free) / (unc - free)
            exit !(rn == 1 && rf != "" && d < 1e-8 && d > -1e-8)
        }' "$F/cmp/compare.csv"
}

@test "compare ctm: one tts_free for both cases, removable none = 1, full from its row" {
    compare_removable ctm
}

@test "compare sumo: one tts_free for both cases, removable none = 1, full from its row" {
    compare_removable sumo
}

@test "compare: SUMO without waves is slower than TTS_min (dense micro traffic)" {
    run awk -F, '$1 == "sumo" && $2 == "none" { n++; if (!($7 > $5)) bad++ } END { print n + 0, bad + 0 }' "$F/cmp/compare.csv"
    assert_output "1 0"
}

# ---- a run refused when its plant opens puts DIR back as it was ----

@test "run: a SUMO that cannot start leaves no new DIR, nor the parents it made (nothing but headers was written)" {
    mkdir "$T/kept"
    run "$CAVSIM" run scenarios/paper.ini --plant sumo --sumo-backend traci \
        --sumo-binary "$T/no-such-sumo" --case none --out "$T/kept/new/run"
    assert_failure 1
    assert_output --partial "did not start"
    [ ! -e "$T/kept/new" ] || fail "a refused run left $(find "$T/kept/new")"
    [ -d "$T/kept" ]
}

@test "run: ... and an empty DIR given by the user stays, empty" {
    mkdir "$T/empty"
    run "$CAVSIM" run scenarios/paper.ini --plant sumo --sumo-backend traci \
        --sumo-binary "$T/no-such-sumo" --case none --out "$T/empty"
    assert_failure 1
    [ -d "$T/empty" ] && [ -z "$(ls -A "$T/empty")" ] || fail "left: $(ls -A "$T/empty")"
}
