#!/usr/bin/env bats
# cavsim calibrate on a corridor (docs/SUMO.md, "Corridor calibration"):
# the merge of scenarios/corridor_onramp.ini and the lane drop of
# scenarios/corridor_lanedrop.ini measured on libsumo, checked against
# bounds that follow from counting and from the demands handed to SUMO;
# a refused calibration; fuel and CO2 summed over a corridor's pieces; a
# merge near the road's end (scenarios/field.ini) counted short of the end.
load helper

setup_file() {
    record onramp "$CAVSIM" calibrate scenarios/corridor_onramp.ini --out "$F/onramp.csv"
    record lanedrop "$CAVSIM" calibrate scenarios/corridor_lanedrop.ini --out "$F/lanedrop.csv"
    record field "$CAVSIM" calibrate scenarios/field.ini --out "$F/field.csv"
}

val() { # val FILE QUANTITY: the value column of that row
    awk -F, -v q="$2" '$1 == q { print $2; found = 1 } END { exit !found }' "$1"
}

@test "calibrate a merge: rows, the CTM's values, the scenario line it prints" {
    assert_recorded_status onramp 0
    run head -1 "$F/onramp.csv"
    assert_output "quantity,value,unit,ctm,comment"
    # the CTM's side: 3 lanes of V sigma = 100 x 60; merge_priority = 0.75
    run grep -E '^merge_capacity,[0-9.]+,veh/h,6000,' "$F/onramp.csv"
    assert_success
    run grep -E '^merge_priority,[0-9.]+,1,0.75,' "$F/onramp.csv"
    assert_success
    share=$(val "$F/onramp.csv" merge_priority)
    run grep -E '^merge_priority = [0-9.]+$' "$F/onramp.out"
    assert_success
    printed=${output#merge_priority = }
    awk -v a="$share" -v b="$printed" 'BEGIN { d = a - b; exit !(d < 0.0005 && d > -0.0005) }'
}

@test "calibrate a merge: saturated on both approaches, flows within what was handed in" {
    assert_recorded_status onramp 0
    cap=$(val "$F/onramp.csv" merge_capacity)
    qd=$(val "$F/onramp.csv" merge_discharge)
    share=$(val "$F/onramp.csv" merge_priority)
    ramp_q=$(val "$F/onramp.csv" merge_ramp_queued)
    main_q=$(val "$F/onramp.csv" merge_main_queued)
    main_in=$(val "$F/onramp.csv" merge_main_in_veh)
    echo "# merge capacity $cap, discharge $qd, main share $share, queued: ramp $ramp_q main $main_q" >&3
    # the ramp's demand (1.2 x 2000 veh/h) waits on it all the window, the main
    # line before the merge is slow in part of it
    awk -v r="$ramp_q" -v m="$main_q" 'BEGIN { exit !(r >= 0.9 && m > 0.2) }'
    # demands: main 0.95 x 3 x 2000 = 5700, ramp 2400: the merge passes at most
    # their sum, at least the main line's own flow (main_in over 600 s)
    awk -v c="$cap" -v q="$qd" -v m="$main_in" 'BEGIN {
        exit !(c <= 5700 + 2400 && q <= c + 1e-9 && q >= m * 6) }'
    # no lane of the three after the merge carries more than the per-lane
    # capacity measured past the lane drop in the lanes that go on (2 lanes):
    # merging only takes capacity away (2 %: a 5-min count's +-1 vehicle a lane
    # and the free run's own 5-min noise)
    lane=$(val "$F/lanedrop.csv" drop_capacity)
    awk -v c="$cap" -v l="$lane" 'BEGIN { exit !(c <= 1.02 * 3 * l / 2) }'
}

@test "calibrate a merge: priority share in [0, 1] and within one lane's reach of 3/4" {
    assert_recorded_status onramp 0
    share=$(val "$F/onramp.csv" merge_priority)
    qd=$(val "$F/onramp.csv" merge_discharge)
    cap=$(val "$F/onramp.csv" merge_capacity)
    # lane counts say 3/4 (three main lanes, one ramp lane).  The ramp, queued,
    # gets at most one lane's capacity c = capacity / 3 and, merging on an
    # acceleration lane, at least half of it: share in [1 - c/q, 1 - c/(2q)]
    awk -v s="$share" -v q="$qd" -v cap="$cap" 'BEGIN { c = cap / 3;
        lo = 1 - c / q; hi = 1 - c / (2 * q);
        exit !(s >= 0 && s <= 1 && s >= lo && s <= hi && lo <= 0.75 && s - 0.75 < 0.1 && 0.75 - s < 0.1) }'
}

@test "calibrate a merge: what passes x_down is what came past x_up and from the ramp" {
    assert_recorded_status onramp 0
    out=$(val "$F/onramp.csv" merge_out_veh)
    main=$(val "$F/onramp.csv" merge_main_in_veh)
    ramp=$(val "$F/onramp.csv" merge_ramp_in_veh)
    stored=$(val "$F/onramp.csv" merge_stored_veh)
    echo "# out $out = main $main + ramp $ramp - stored $stored" >&3
    awk -v o="$out" -v m="$main" -v r="$ramp" -v s="$stored" 'BEGIN {
        d = o - (m + r - s); exit !(r > 0 && d <= 1 && d >= -1) }'
}

@test "calibrate a merge 250 m before the road's end: counted 100 m short of it, all of it" {
    # field.ini's on-ramp joins the cell at 4.7 km of a 5-km road: 500 m past
    # it is beyond the road, and a point in its last metres is crossed by
    # vehicles next read on the gate (a read every 1.2 s moves one ~40 m)
    assert_recorded_status field 0
    run grep -E '^merge_capacity,[0-9.]+,veh/h,[0-9.]+,"best 5-min flow at 4.90 km \(200 m past on-ramp 1.s merge at 4.70 km\)' "$F/field.csv"
    assert_success
    out=$(val "$F/field.csv" merge_out_veh)
    main=$(val "$F/field.csv" merge_main_in_veh)
    ramp=$(val "$F/field.csv" merge_ramp_in_veh)
    stored=$(val "$F/field.csv" merge_stored_veh)
    echo "# out $out = main $main + ramp $ramp - stored $stored" >&3
    awk -v o="$out" -v m="$main" -v r="$ramp" -v s="$stored" 'BEGIN {
        d = o - (m + r - s); exit !(r > 0 && d <= 1 && d >= -1) }'
}

@test "calibrate a lane drop: free capacity, discharge from its queue, conservation" {
    assert_recorded_status lanedrop 0
    cap=$(val "$F/lanedrop.csv" drop_capacity)
    qd=$(val "$F/lanedrop.csv" drop_discharge)
    out=$(val "$F/lanedrop.csv" drop_out_veh)
    main=$(val "$F/lanedrop.csv" drop_main_in_veh)
    stored=$(val "$F/lanedrop.csv" drop_stored_veh)
    echo "# lane drop: capacity $cap, discharge $qd" >&3
    run grep -E '^drop_capacity,[0-9.]+,veh/h,4000,' "$F/lanedrop.csv"
    assert_success
    run grep -E '^drop_discharge,[0-9.]+,veh/h,3600,' "$F/lanedrop.csv"
    assert_success
    # two lanes pass less than the 4800 veh/h handed in (1.2 x 2 x 2000) and
    # than their free capacity; a queue's discharge is below it
    awk -v c="$cap" -v q="$qd" 'BEGIN { exit !(q < c && c < 4800 && q > 0.5 * c) }'
    awk -v o="$out" -v m="$main" -v s="$stored" 'BEGIN { d = o - (m - s); exit !(d <= 1 && d >= -1) }'
    run grep -E '^alpha = 0\.[0-9]+$' "$F/lanedrop.out"
    assert_success
    # no merge on this corridor: no merge rows
    run grep -c '^merge_' "$F/lanedrop.csv"
    assert_output 0
}

@test "calibrate a corridor: bad input refused before FILE is touched" {
    echo keep > "$T/c.csv"
    cp "$T/c.csv" "$T/c.ref"
    sed 's/^onramp_km = .*/onramp_km = 0.05/' scenarios/corridor_onramp.ini > "$T/bad.ini"
    run "$CAVSIM" calibrate "$T/bad.ini" --out "$T/c.csv"
    assert_failure 2
    assert_output --regexp "^cavsim: .*bad.ini:[0-9]+: onramp_km: on-ramp 1 at 0.05 km is outside the road"
    assert_same "$T/c.csv" "$T/c.ref"
    run "$CAVSIM" calibrate scenarios/corridor_onramp.ini --sumo-net build/sumo/freeway.net.xml \
        --out "$T/c.csv"
    assert_failure 2
    assert_output --regexp "sumo-net: calibrate on a corridor runs the corridor's own network"
    assert_same "$T/c.csv" "$T/c.ref"
}

# Sum of an attribute over the edges matching a regex, over all intervals.
edge_sum() {
    "$PYTHON" - "$1" "$2" "$3" <<'PY'
import re, sys, xml.etree.ElementTree as ET
print(sum(float(e.get(sys.argv[2])) for e in ET.parse(sys.argv[1]).getroot().iter("edge")
          if re.fullmatch(sys.argv[3], e.get("id"))))
PY
}

@test "corridor on SUMO: fuel and CO2 are those of its pieces and on-ramps, as SUMO meters them" {
    "$CAVSIM" run scenarios/corridor_onramp.ini --plant sumo --case none --seed 2 \
        --set duration_h=0.1 --set wave_start_max_h=0.05 --set onramp_t_h=0 --set onramp_vehh=1800 \
        --sumo-output edgedata --out "$T/f" > /dev/null
    fuel=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "fuel_kg") k = i } NR == 2 { print $k }' "$T/f/summary.csv")
    co2=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "co2_kg") k = i } NR == 2 { print $k }' "$T/f/summary.csv")
    e="$T/f/sumo/none/edgedata_emissions.xml"
    all=$(edge_sum "$e" fuel_abs 'm[0-9]+|on[0-9]+')
    sc=$(edge_sum "$e" CO2_abs 'm[0-9]+|on[0-9]+')
    ramp=$(edge_sum "$e" fuel_abs 'on[0-9]+')
    first=$(edge_sum "$e" fuel_abs 'm0')
    echo "# fuel $fuel kg; SUMO's edgedata on the pieces and on-ramps $all mg (on-ramp $ramp, m0 $first)" >&3
    # the plant samples the rates once per T, SUMO's meandata every step: 2 %
    # as for the paper's road (docs/SUMO.md); the ramp and the other pieces
    # are in it (more than m0 alone by more than the tolerance)
    awk -v f="$fuel" -v c="$co2" -v s="$all" -v sc="$sc" -v r="$ramp" -v m="$first" 'BEGIN {
        ok = f > 0 && r > 0 && (f * 1e6 - s) / s < 0.02 && (s - f * 1e6) / s < 0.02 &&
             (c * 1e6 - sc) / sc < 0.02 && (sc - c * 1e6) / sc < 0.02 &&
             f * 1e6 > 1.05 * m && f * 1e6 - r < 0.98 * s
        exit !ok }'
}
