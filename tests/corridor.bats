# corridor.bats - the corridor keys from the command line: the paper's road
# is unchanged by them at their defaults, the two shipped corridors run and
# sweep on the CTM and reload from their params.ini, a bad corridor is
# refused with one line naming the key, and the SUMO plant takes a
# corridor (tests/corridor_sumo.bats tests it on SUMO).
load helper

@test "corridor keys at their defaults leave a paper-road run byte-identical" {
    "$CAVSIM" run scenarios/short.ini --case adaptive --seed 3 --out "$T/plain" >/dev/null
    "$CAVSIM" run scenarios/short.ini --case adaptive --seed 3 --set lanes_ref=2 \
        --set onramp_cap_vehh=2000 --set merge_priority=0.75 --set ramp_measured=0 \
        --out "$T/dflt" >/dev/null
    for f in density.csv estimate.csv cavs.csv waves.csv; do
        assert_same "$T/plain/$f" "$T/dflt/$f"
    done
    run grep -c 'corridor\|lanes_ref\|onramp\|offramp' "$T/plain/params.ini"
    assert_output 0
    diff <(grep -v '^; overrides' "$T/plain/params.ini") \
        <(grep -v '^; overrides' "$T/dflt/params.ini")
}

@test "the on-ramp corridor runs on the CTM and its params.ini redoes the run" {
    "$CAVSIM" run scenarios/corridor_onramp.ini --case adaptive --seed 2 --out "$T/a" >/dev/null
    grep -q '^\[corridor\]' "$T/a/params.ini"
    grep -q '^onramp_vehh = 1200,1800,1200' "$T/a/params.ini"
    "$CAVSIM" run "$T/a/params.ini" --case adaptive --seed 2 --out "$T/b" >/dev/null
    for f in density.csv estimate.csv cavs.csv waves.csv; do
        assert_same "$T/a/$f" "$T/b/$f"
    done
}

@test "the on-ramp's queue counts in the TTS: no ramp demand, less TTS" {
    "$CAVSIM" run scenarios/corridor_onramp.ini --case none --seed 2 --out "$T/a" >/dev/null
    "$CAVSIM" run scenarios/corridor_onramp.ini --case none --seed 2 \
        --set onramp_vehh=0,0,0 --out "$T/b" >/dev/null
    run "$PYTHON" -c 'import csv,sys
a, b = (float(next(csv.DictReader(open(f)))["tts_veh_h"]) for f in sys.argv[1:])
print(a > b)' "$T/a/summary.csv" "$T/b/summary.csv"
    assert_output True
}

@test "both corridors sweep on the CTM with the paper's controller" {
    for s in onramp lanedrop; do
        "$CAVSIM" sweep scenarios/corridor_$s.ini --jobs 1 --runs 2 --set sweep.gap_km=0.5 \
            --set sweep.p_probe=0.3 --out "$T/$s.csv" 2>/dev/null
        assert_lines_count "$T/$s.csv" 11 # header + 5 cases x 2 runs
        run grep -c "^ctm," "$T/$s.csv"
        assert_output 10
    done
}

@test "a bad corridor is one line naming the key, exit 2" {
    local bad=(
        "onramp_km=0.05:onramp_km: on-ramp 1 at 0.05 km is outside the road"
        "offramp_share=1.5:offramp_share:"
        "section_km=0,2.55:section_km: section 2 starts at 2.55 km, not on a cell edge"
        "section_lanes=3,0:section_lanes:"
        "onramp_vehh=-5,1800,1200:onramp_vehh:"
        "merge_priority=2:merge_priority:"
        "observer=enkf:observer: observer enkf does not model a corridor"
        "sweep.observer=paper,enkf:sweep.observer: only the paper's observer models a corridor"
        "offramp_km=2.95:offramp_km: off-ramp 1 (2.95 km) and on-ramp 1 (3.05 km) meet at the same cell edge (3 km)"
        "onramp_vehh=1.7e308,1800,1200:onramp_vehh: on-ramp 1's demand 1.7e+308 veh/h (value 1) exceeds the capacity of the road where it joins, V sigma lanes/lanes_ref = 6000 veh/h"
        "offramp_km=0:offramp_km: off-ramp 1 at 0 km is outside the road: an off-ramp leaves a cell after the first"
    )
    for b in "${bad[@]}"; do
        local set=${b%%:*} want=${b#*:}
        local args=(--set "$set")
        case $set in section_*) args+=(--set section_km=0,2.5 --set section_lanes=3,2) ;; esac
        [[ $set == section_lanes=* ]] && args=(--set section_km=0,2.5 --set "$set")
        [[ $set == section_km=* ]] && args=(--set "$set" --set section_lanes=3,2)
        run "$CAVSIM" run scenarios/corridor_onramp.ini "${args[@]}" --out "$T/x"
        assert_failure 2
        assert_output --partial "cavsim: --set: $want"
        assert_lines_count <(echo "$output") 1
        [ ! -e "$T/x" ]
    done
}

@test "a bad corridor line in a file names the file's line" {
    sed 's/^offramp_share = 0.1/offramp_share = 0.1, 0.2/' scenarios/corridor_onramp.ini \
        > "$T/bad.ini"
    run "$CAVSIM" run "$T/bad.ini" --out "$T/x"
    assert_failure 2
    assert_output --regexp "^cavsim: .*bad.ini:[0-9]+: offramp_share: offramp_share has 2 values for the 1 off-ramps"
    assert_lines_count <(echo "$output") 1
}

@test "the SUMO plant no longer refuses a corridor (tests/corridor_sumo.bats runs them)" {
    run "$CAVSIM" run scenarios/corridor_lanedrop.ini --plant sumo --case none --set duration_h=0.05 \
        --set wave_start_max_h=0.02 --out "$T/s"
    assert_success
    refute_output --partial "the SUMO plant runs only the paper's uniform road"
    grep -q '^corridor_lanedrop,sumo,none,' "$T/s/summary.csv"
}

@test "measured on-ramps change the estimate, never the road" {
    "$CAVSIM" run scenarios/corridor_onramp.ini --case none --seed 5 --out "$T/mean" >/dev/null
    "$CAVSIM" run scenarios/corridor_onramp.ini --case none --seed 5 --set ramp_measured=1 \
        --set noise=0.3 --out "$T/meas" >/dev/null
    assert_same "$T/mean/density.csv" "$T/meas/density.csv"
    ! cmp -s "$T/mean/estimate.csv" "$T/meas/estimate.csv"
    grep -q '^ramp_measured = 1' "$T/meas/params.ini"
}

@test "the hand-over works across the lane drop: actuators upstream of it slow for a wave beyond it" {
    "$CAVSIM" run scenarios/corridor_lanedrop.ini --case full --seed 2 --out "$T/f" >/dev/null
    # actuator rows commanded below V at 0 <= y < 3 km while the tracker's wave head is beyond 3 km
    run "$PYTHON" -c 'import csv, collections, sys
heads = collections.defaultdict(list)
for r in csv.DictReader(open(sys.argv[1] + "/waves.csv")):
    if r["source"] == "tracker":
        heads[r["t_s"]].append(float(r["head_km"]))
n = sum(1 for r in csv.DictReader(open(sys.argv[1] + "/cavs.csv"))
        if r["type"] == "actuator" and float(r["u_kmh"]) < 100 and float(r["y_km"]) < 3
        and any(h > 3 for h in heads[r["t_s"]]))
print(n > 0)' "$T/f"
    assert_output True
    # and control pays: its TTS is below the uncontrolled run of the same draw
    run "$PYTHON" -c 'import csv,sys
r = next(csv.DictReader(open(sys.argv[1])))
print(float(r["tts_veh_h"]) < float(r["tts_unc_veh_h"]))' "$T/f/summary.csv"
    assert_output True
}

@test "an off-ramp in the first cell is refused before SUMO or netconvert starts, naming the file's line" {
    # a netconvert that notes it was asked, in a build/sumo/ of this test's
    # own (networks are found relative to the working directory)
    mkdir -p "$T/bin" "$T/w/build/sumo"
    printf '#!/bin/sh\ntouch "%s/netconvert.ran"\nexec %s "$@"\n' "$T" "$(command -v netconvert)" \
        > "$T/bin/netconvert"
    chmod +x "$T/bin/netconvert"
    ln -s "$ROOT/build/sumo/freeway.net.xml" "$ROOT/build/sumo/vtypes.add.xml" "$T/w/build/sumo/"
    sed 's/^offramp_km = 1.55/offramp_km = 0.05/' scenarios/corridor_onramp.ini > "$T/w/off0.ini"
    local line
    line=$(grep -n '^offramp_km' "$T/w/off0.ini" | cut -d: -f1)
    local PATH="$T/bin:$PATH"
    cd "$T/w"
    run "$CAVSIM" run off0.ini --plant sumo --case none --out "$T/s"
    assert_failure 2
    assert_output --regexp "^cavsim: off0.ini:$line: offramp_km: off-ramp 1 at 0.05 km is outside the road"
    assert_lines_count <(echo "$output") 1
    [ ! -e "$T/s" ] && [ ! -e "$T/netconvert.ran" ]
    [ -z "$(ls build/sumo | grep corridor_)" ]
}

@test "an off-ramp taking more than the on-ramps bring lowers tts_min to the corridor's free flow" {
    # corridor_onramp, beta = 0.5 at 1.55 km (cell 15): 16 cells at q0/V =
    # 48 veh/km, 34 at 24; the on-ramp's mean 1410 veh/h (1200 for 0.25 h,
    # 1800 for 0.35, 1200 for 0.4) joins cell 30: 20 cells at 14.1 veh/km;
    # 0.1 km and 1 h each: 76.8 + 81.6 + 28.2 = 186.6 veh*h (the paper's
    # q0/V l t_sim = 240 would exceed the TTS of free flow)
    "$CAVSIM" run scenarios/corridor_onramp.ini --case none --seed 1 --set offramp_share=0.5 \
        --out "$T/half" > /dev/null
    run "$PYTHON" -c 'import csv,sys
r = next(csv.DictReader(open(sys.argv[1])))
print(r["tts_min_veh_h"], float(r["tts_veh_h"]) >= float(r["tts_min_veh_h"]))' "$T/half/summary.csv"
    assert_output "186.6 True"
    # beta = 0.1 (shipped): the on-ramp brings more than the off-ramp takes, 240 stays
    "$CAVSIM" run scenarios/corridor_onramp.ini --case none --seed 1 --out "$T/ten" > /dev/null
    run "$PYTHON" -c 'import csv,sys
print(next(csv.DictReader(open(sys.argv[1])))["tts_min_veh_h"])' "$T/ten/summary.csv"
    assert_output 240
}
