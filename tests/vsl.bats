#!/usr/bin/env bats
# vsl.bats - the controller vsl (SPECIALIST, Hegyi et al. 2008) on real SUMO:
# the signs' limits as the max speed of one edge per sign (docs/MODEL.md
# section 15, docs/SUMO.md).
#  - one wave on sumo_fit.ini (waves_max = 1, 0.4 h, the wave within the
#    first 6 min), seed 3: the first of seeds 1-4 whose wave SPECIALIST finds
#    resolvable on this plant (on 1 and 2 the first zone's slowed traffic
#    raises the estimate upstream of the tail above sigma, and no second plan
#    follows).  A jam cell is one at or above wave_detect_rho (read from the
#    run's params.ini).  Case detectors: uncontrolled the jam crosses the
#    whole segment (it reaches cell 0, as on the CTM, tests/test_controller_vsl.c);
#    with the signs it lasts at most half as long, ends inside the segment,
#    and TTS falls; SPECIALIST's own condition, no secondary jam released
#    from the limited zone: at every step the jam cells are one block (no
#    second jam upstream of the first, where the zone is) and they form one
#    stretch of time (none after the jam is gone);
#  - vsl_compliance = 0 gives the TTS of case none exactly (no limit is ever
#    set: an edge's speed changes only when its sign does);
#  - traci gives the libsumo run's TTS;
#  - the network with signs: ceil(l / s) edges main0.., every one s long but
#    the last, l - (n - 1) s, no internal lanes; the default network is not
#    touched, nor a signs network built, by a run without vsl (a 4 km road);
#  - vsl on a corridor on SUMO (run --plant sumo, compare) is refused before
#    any file is made (the corridor's network has no sign edges), on the CTM
#    it runs;
#  - bad input: one line, exit 2.
load helper

S="--set waves_max=1 --set duration_h=0.4 --set wave_start_max_h=0.1 --seed 3"

setup_file() {
    load helper
    # shellcheck disable=SC2086
    {
        record ctl "$CAVSIM" run scenarios/sumo_fit.ini --plant sumo --controller vsl \
            --case detectors $S --out "$F/ctl"
        record none "$CAVSIM" run scenarios/sumo_fit.ini --plant sumo --controller vsl \
            --case none $S --out "$F/none"
        record c0 "$CAVSIM" run scenarios/sumo_fit.ini --plant sumo --controller vsl \
            --case detectors --set vsl_compliance=0 $S --out "$F/c0"
        record traci "$CAVSIM" run scenarios/sumo_fit.ini --plant sumo --sumo-backend traci \
            --controller vsl --case detectors $S --out "$F/traci"
    }
}

# col FILE COLUMN: COLUMN of FILE's first row
col() {
    awk -F, -v c="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == c) k = i } NR == 2 { print $k }' "$1"
}

# jam DIR: "<steps with a jam cell> <most upstream jam cell> <steps whose
# jam cells are not one block> <jam stretches in time>" of DIR/density.csv,
# a jam cell one at or above DIR/params.ini's wave_detect_rho
jam() {
    "$PYTHON" - "$1" <<'PY'
import configparser, csv, sys
from collections import defaultdict
c = configparser.ConfigParser(inline_comment_prefixes=(";",))
c.read(sys.argv[1] + "/params.ini")
thr = next(float(s["wave_detect_rho"]) for s in c.values() if "wave_detect_rho" in s)
cells, times = defaultdict(list), set()
for r in csv.DictReader(open(sys.argv[1] + "/density.csv")):
    times.add(float(r["t_s"]))
    if float(r["rho_veh_per_km"]) >= thr:
        cells[float(r["t_s"])].append(int(r["cell"]))
order = sorted(times)
steps = [i for i, t in enumerate(order) if t in cells]
split = sum(1 for v in cells.values() if max(v) - min(v) + 1 != len(v))
stretches = sum(1 for a, b in zip([-2] + steps, steps) if b != a + 1)
up = min((min(v) for v in cells.values()), default=-1)
print(len(steps), up, split, stretches)
PY
}

@test "the runs exit 0" {
    for r in ctl none c0 traci; do
        assert_recorded_status "$r" 0
    done
}

@test "vsl resolves the wave: the jam lasts at most half as long, ends inside the segment, less TTS" {
    read -r n_ctl up_ctl _ _ <<< "$(jam "$F/ctl")"
    read -r n_none up_none _ _ <<< "$(jam "$F/none")"
    # uncontrolled the wave crosses the whole segment (its jam reaches cell 0)
    [ "$up_none" -eq 0 ] || fail "uncontrolled jam reached only cell $up_none"
    [ "$n_ctl" -gt 0 ] || fail "no jam with control: nothing to resolve"
    [ $((2 * n_ctl)) -le "$n_none" ] || fail "jam $n_ctl steps against $n_none uncontrolled"
    [ "$up_ctl" -gt 0 ] || fail "the controlled jam crossed the segment too"
    "$PYTHON" -c "import sys; sys.exit(not $(col "$F/ctl/summary.csv" tts_veh_h) < $(col "$F/none/summary.csv" tts_veh_h))"
}

@test "no secondary jam released from the zone: one block of jam cells per step, one stretch in time" {
    read -r _ _ split stretches <<< "$(jam "$F/ctl")"
    assert_equal "$split $stretches" "0 1"
}

@test "compliance 0: the TTS of no limits, exactly; compliance 1 differs" {
    assert_equal "$(col "$F/c0/summary.csv" tts_veh_h)" "$(col "$F/none/summary.csv" tts_veh_h)"
    [ "$(col "$F/ctl/summary.csv" tts_veh_h)" != "$(col "$F/none/summary.csv" tts_veh_h)" ]
}

@test "traci gives the libsumo run's TTS" {
    assert_equal "$(col "$F/traci/summary.csv" tts_veh_h)" "$(col "$F/ctl/summary.csv" tts_veh_h)"
}

@test "the network with signs: ceil(l / s) edges, s long but the last, no internal lanes" {
    own_sumo_dir # no signs network cached there yet
    net=build/sumo/freeway_5000m_signs300m.net.xml
    run "$CAVSIM" run scenarios/sumo_fit.ini --plant sumo --controller vsl --case detectors \
        --set vsl_sign_spacing_km=0.3 --set duration_h=0.01 --set wave_start_max_h=0 --out "$T/n"
    assert_success
    # 5000 / 300 = 16.7: 17 signs, 16 of 300 m, the last 5000 - 16 * 300 = 200 m
    got=$(grep -o '<lane id="main[0-9]*_0" index="0" speed="27.78" length="[0-9.]*"' "$net" |
        sed 's/.*id="main\([0-9]*\)_0".*length="\([0-9.]*\)"/\1 \2/' | sort -n)
    want=$(for k in $(seq 0 15); do echo "$k 300.00"; done; echo "16 200.00")
    assert_equal "$got" "$want"
    run grep -c 'id=":' "$net"
    assert_output 0
}

@test "without vsl the default network is used and no signs network is built" {
    own_sumo_dir # a build/sumo/ of its own: no 4 km network, no signs network yet
    sum=$(md5sum < build/sumo/freeway.net.xml)
    run "$CAVSIM" run scenarios/sumo_fit.ini --plant sumo --case adaptive --set road_km=4 \
        --set duration_h=0.01 --set wave_start_max_h=0 --out "$T/p"
    assert_success
    grep -q '<lane id="main_0" index="0" speed="27.78" length="4000.00"' build/sumo/freeway_4000m.net.xml
    run compgen -G 'build/sumo/freeway_4000m_signs*'
    assert_failure
    assert_equal "$(md5sum < build/sumo/freeway.net.xml)" "$sum"
}

@test "vsl on a corridor: refused on SUMO before any file is made (no sign edges), runs on the CTM" {
    # a netconvert that notes it was asked, and a build/sumo/ of this test's
    # own with no corridor network cached (networks are found beside the
    # default one, relative to the working directory), so that a run that
    # went ahead would have to build one
    mkdir -p "$T/bin" "$T/w/build/sumo"
    printf '#!/bin/sh\ntouch "%s/netconvert.ran"\nexec %s "$@"\n' "$T" "$(command -v netconvert)" \
        > "$T/bin/netconvert"
    chmod +x "$T/bin/netconvert"
    ln -s "$ROOT/build/sumo/freeway.net.xml" "$ROOT/build/sumo/vtypes.add.xml" "$T/w/build/sumo/"
    ln -s "$ROOT/scenarios" "$T/w/scenarios"
    local PATH="$T/bin:$PATH"
    cd "$T/w"
    run "$CAVSIM" run scenarios/corridor_onramp.ini --plant sumo --controller vsl \
        --case detectors --out "$T/corr"
    assert_failure 2
    assert_output "cavsim: controller: 'vsl' shows speed-limit signs, which the SUMO plant builds as one edge per sign on the paper's road only, not on a corridor's network (its pieces and ramps): run it on a corridor with --plant ctm"
    [ ! -e "$T/corr" ]
    # compare runs both plants: refused before its CTM runs, no directory
    run "$CAVSIM" compare scenarios/corridor_onramp.ini --controller vsl --out "$T/cmp"
    assert_failure 2
    assert_output --partial "cavsim: controller: 'vsl' shows speed-limit signs"
    [ "${#lines[@]}" -eq 1 ]
    [ ! -e "$T/cmp" ]
    [ ! -e "$T/netconvert.ran" ] # no network built
    # a sweep too, vsl alone or one variant among others: no CSV, sidecar or lock
    for c in vsl 'paper,vsl+u_min_kmh=10'; do
        run "$CAVSIM" sweep scenarios/corridor_onramp.ini --plant sumo --set "sweep.controller=$c" \
            --set cases=none,detectors --runs 1 --jobs 1 --out "$T/sw.csv"
        assert_failure 2
        assert_output --partial "cavsim: controller: 'vsl' shows speed-limit signs"
        run compgen -G "$T/sw.csv*"
        assert_failure
    done
    [ ! -e "$T/netconvert.ran" ]
    # the control: the paper's law on the same corridor builds its network
    # there (0.1 h, its on-ramp's demand blocks within it: which network a
    # run builds does not depend on its length, nor on the demand)
    sed 's/^onramp_t_h = 0, 0.25, 0.6$/onramp_t_h = 0, 0.03, 0.06/' scenarios/corridor_onramp.ini \
        > "$T/onramp_short.ini"
    run "$CAVSIM" run "$T/onramp_short.ini" --plant sumo --set duration_h=0.1 \
        --set wave_start_max_h=0.05 --out "$T/corr_paper"
    assert_success
    [ -e "$T/netconvert.ran" ]
    run compgen -G "$T/w/build/sumo/corridor_*.net.xml"
    assert_success
    cd "$ROOT"
    run "$CAVSIM" run scenarios/corridor_onramp.ini --plant ctm --controller vsl \
        --case detectors --out "$T/corr_ctm"
    assert_success
    [ -s "$T/corr_ctm/summary.csv" ]
}

@test "bad input: --sumo-net with vsl, compliance out of range: one line, exit 2" {
    run "$CAVSIM" run scenarios/sumo_fit.ini --plant sumo --controller vsl \
        --sumo-net build/sumo/freeway.net.xml --out "$T/b1"
    assert_failure 2
    assert_output "cavsim: build/sumo/freeway.net.xml: sumo-net: controller vsl shows speed-limit signs, which need cavsim's network with one edge per sign: leave out --sumo-net"
    run "$CAVSIM" run scenarios/sumo_fit.ini --plant sumo --controller vsl \
        --set vsl_compliance=1.5 --out "$T/b2"
    assert_failure 2
    assert_output "cavsim: --set: vsl_compliance: vsl_compliance (1.5) must be in [0, 1]"
    [ ! -e "$T/b2" ]
}
