#!/usr/bin/env bats
# cli_run.bats - `cavsim run`: the files a run writes, their determinism,
# params.ini redoing the run, and bad input on the command line (exit 2, one
# line naming the key, file:line or option).  Uses scenarios/short.ini for
# speed.  setup_file runs every command once, recording its status and
# output; each test checks one thing of what was recorded.
load helper

S=scenarios/short.ini

setup_file() {
    load helper
    # ---- run ----
    record run_a "$CAVSIM" run "$S" --seed 3 --case adaptive --out "$F/a"
    record run_n "$CAVSIM" run "$S" --seed 3 --out "$F/n"
    record run_b "$CAVSIM" run "$S" --seed 3 --case adaptive --out "$F/b"
    record run_p "$CAVSIM" run "$F/a/params.ini" --case adaptive --out "$F/p"
    record run_c "$CAVSIM" run "$S" --seed 4 --case adaptive --out "$F/c"
    record sigma130 "$CAVSIM" run scenarios/paper.ini --set sigma=130 --out "$F/x"
    printf '[scenario]\nname = bad\nbogus_key = 1\n' > "$F/bad.ini"
    record badkey "$CAVSIM" run "$F/bad.ini" --out "$F/x"
    record badcase "$CAVSIM" run "$S" --case nonsense --out "$F/x"
    record badopt "$CAVSIM" run "$S" --bogus --out "$F/x"
    record noout "$CAVSIM" run "$S"
    record sumo2km "$CAVSIM" run "$S" --plant sumo --sumo-net build/sumo/freeway.net.xml --out "$F/x"
}

# ---- run: outputs, determinism ----

@test "run exits 0" {
    assert_recorded_status run_a 0
}

@test "run writes density.csv" {
    [ -s "$F/a/density.csv" ]
}

@test "run writes estimate.csv" {
    [ -s "$F/a/estimate.csv" ]
}

@test "run writes cavs.csv" {
    [ -s "$F/a/cavs.csv" ]
}

@test "run writes waves.csv" {
    [ -s "$F/a/waves.csv" ]
}

@test "run writes summary.csv" {
    [ -s "$F/a/summary.csv" ]
}

@test "run writes params.ini" {
    [ -s "$F/a/params.ini" ]
}

@test "density.csv has cells x steps rows (20 x 200 + header)" {
    assert_lines_count "$F/a/density.csv" 4001
}

@test "density.csv header" {
    run head -1 "$F/a/density.csv"
    assert_output "t_s,cell,rho_veh_per_km"
}

@test "waves.csv header" {
    run head -1 "$F/a/waves.csv"
    assert_output "t_s,wave,tail_cell,head_cell,head_km,rho_c,source"
}

@test "summary.csv has one row" {
    assert_lines_count "$F/a/summary.csv" 2
}

@test "summary names case and seed" {
    run grep '^short,ctm,adaptive,3,' "$F/a/summary.csv"
    assert_success
}

@test "summary lists the override" {
    run grep ',seed=3,' "$F/a/summary.csv"
    assert_success
}

@test "stdout reports the delay ratio" {
    run grep 'delay ratio' "$F/run_a.out"
    assert_success
}

@test "stdout reports the removable ratio" {
    run grep 'removable ratio' "$F/run_a.out"
    assert_success
}

@test "summary.csv has tts_free_veh_h,removable_ratio after delay_ratio" {
    run grep '^scenario,.*,delay_ratio,tts_free_veh_h,removable_ratio,messages,' "$F/a/summary.csv"
    assert_success
}

@test "run of case none: the same tts_free, removable ratio 1 or empty" {
    assert_recorded_status run_n 0
    run awk -F, -v f="$F/a/summary.csv" '
        BEGIN { getline < f; getline < f; split($0, a, ","); free = a[13] }
        NR == 2 { exit !($13 == free && ($14 == 1 || ($14 == "" && $11 - $13 < 1))) }' "$F/n/summary.csv"
    assert_success
}

@test "same seed gives byte-identical run files" {
    assert_recorded_status run_b 0
    for f in density estimate cavs waves; do
        [ "$(wc -l < "$F/a/$f.csv")" -gt 1 ] || fail "$f.csv has no rows"
        assert_same "$F/a/$f.csv" "$F/b/$f.csv"
    done
}

@test "params.ini redoes the run exactly" {
    assert_recorded_status run_p 0
    for f in density estimate cavs waves; do
        assert_same "$F/a/$f.csv" "$F/p/$f.csv"
    done
}

@test "a different seed gives different densities" {
    assert_recorded_status run_c 0
    run cmp -s "$F/a/density.csv" "$F/c/density.csv"
    assert_failure
}

# ---- run: bad input ----

@test "sigma=130 exits 2" {
    assert_recorded_status sigma130 2
}

@test "sigma=130 message names sigma" {
    run grep sigma "$F/sigma130.err"
    assert_success
}

@test "the message is one line" {
    assert_one_line "$F/sigma130.err"
}

@test "unknown key exits 2" {
    assert_recorded_status badkey 2
}

@test "unknown key names file:line" {
    run grep "bad.ini:3:" "$F/badkey.err"
    assert_success
}

@test "unknown case exits 2" {
    assert_recorded_status badcase 2
}

@test "... in one line listing the six cases" {
    assert_one_line "$F/badcase.err" 'none, predefined, adaptive, all, full, detectors'
}

# The help's list and the refusal's (made from the registry) are the same.
@test "run --help lists every controller the registry knows and every case" {
    known=$(builtin_controllers)
    [[ "$known" == "paper, jad, followerstopper, pi_sat, vsl"* ]] # the first ones keep their places
    run "$CAVSIM" run --help
    assert_success
    assert_output --partial "of $known (default paper;"
    assert_output --partial 'one of none, predefined, adaptive, all, full, detectors'
    run "$CAVSIM" run scenarios/paper.ini --controller nosuch --out "$T/x"
    assert_failure 2
    assert_output --partial "(known: $known)"
}

@test "a bad option exits 2" {
    assert_recorded_status badopt 2
}

@test "... in one line, prefixed, naming it" {
    assert_one_line "$F/badopt.err" '^cavsim: run: .*--bogus'
}

@test "missing --out exits 2" {
    assert_recorded_status noout 2
}

@test "--plant sumo on a 2 km scenario with the 5 km --sumo-net exits 2" {
    assert_recorded_status sumo2km 2
}

@test "... naming road_km" {
    run grep road_km "$F/sumo2km.err"
    assert_success
}
