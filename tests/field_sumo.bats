#!/usr/bin/env bats
# field_sumo.bats - scenarios/field.ini on SUMO (libsumo): no gate closes
# for its drawn waves (sumo_gate = 0), and stop-and-go waves emerge at its
# on-ramp by themselves (sumo_drivers = field) and run upstream at a speed
# in the band measured on real freeways (docs/SUMO.md, "field.ini").
load helper

setup_file() {
    # 18 minutes of field.ini as it is (its drawn waves in the draw), with
    # every vehicle's trajectory; seed 4 breaks down within 5 minutes
    record waves "$CAVSIM" run scenarios/field.ini --plant sumo --case none --seed 4 \
        --set duration_h=0.3 --set wave_start_max_h=0.3 --sumo-output fcd --out "$F/w"
}

@test "field.ini on SUMO: the drawn waves close no gate (sumo_gate = 0); with sumo_gate = 1 they do" {
    short=(--plant sumo --case none --seed 4 --set duration_h=0.1 --set wave_start_max_h=0.05)
    "$CAVSIM" run scenarios/field.ini "${short[@]}" --out "$T/drawn" >/dev/null
    "$CAVSIM" run scenarios/field.ini "${short[@]}" --set waves_min=0 --set waves_max=0 \
        --out "$T/none" >/dev/null
    "$CAVSIM" run scenarios/field.ini "${short[@]}" --set sumo_gate=1 --out "$T/gate" >/dev/null
    # the draw holds 10-16 waves starting within the run, and SUMO never sees them
    assert_same "$T/drawn/density.csv" "$T/none/density.csv"
    assert_same "$T/drawn/cavs.csv" "$T/none/cavs.csv"
    run cmp -s "$T/drawn/density.csv" "$T/gate/density.csv"
    assert_failure
    # so the run without waves is the run itself: nothing for the removable ratio
    run "$PYTHON" -c 'import csv,sys
r = next(csv.DictReader(open(sys.argv[1])))
print(r["tts_veh_h"] == r["tts_free_veh_h"], r["removable_ratio"] == "")' "$T/drawn/summary.csv"
    assert_output "True True"
}

@test "field.ini on SUMO: stop-and-go emerges at the merge and its fronts run upstream in the field's band" {
    assert_recorded_status waves 0
    # From every vehicle's speed, each 0.1-km cell's mean speed every T on
    # 3.0-4.6 km (upstream of the merge at 4.7 km).  A cell stops and goes
    # once when its speed falls below 10 km/h after being above 30 (the stop
    # rule of analysis/stopgo.py); stop-and-go is a cell doing it twice.
    # A front moves upstream: each stop at a cell is met at the cell 0.5 km
    # upstream 30-250 s later (the same jam at 7-60 km/h: a jam 200 s behind
    # is another one); the median lag gives its speed, which must lie in the
    # field's -15 to -20 km/h (Stipdonk et al., Kerner's line J) widened by
    # what the cells allow: a stop is seen to a step and a cell (3.6 s and
    # 0.1 km at ~17 km/h: 21 s) at each end of a 106-s lag, so -12 to -25.
    run "$PYTHON" - "$F/w/sumo/none/fcd.xml" <<'EOF'
import sys, xml.parsers.expat
STEP, CELL, X0, X1, DX = 3.6, 100.0, 3000.0, 4600.0, 5
t0, cur, sums = [None], [0], {}
def start(name, a):
    if name == "timestep":
        t = float(a["time"])
        t0[0] = t if t0[0] is None else t0[0]
        cur[0] = int(round((t - t0[0]) / STEP))
    elif name == "vehicle" and a["lane"].startswith("m"):  # main-line pieces m0, m1, ...
        x = float(a["x"])
        if X0 - DX * CELL <= x < X1:
            s = sums.setdefault((cur[0], int(x // CELL)), [0.0, 0])
            s[0] += float(a["speed"]) * 3.6
            s[1] += 1
p = xml.parsers.expat.ParserCreate()
p.StartElementHandler = start
p.ParseFile(open(sys.argv[1], "rb"))
cells = range(int(X0 // CELL) - DX, int(X1 // CELL))
stops = {}
for c in cells:
    ev, going = [], True
    for i in range(cur[0] + 1):
        s = sums.get((i, c))
        if not s:
            continue
        v = s[0] / s[1]
        if going and v < 10:
            ev.append(i * STEP)
            going = False
        elif v > 30:
            going = True
    stops[c] = ev
measured = [c for c in cells if c * CELL >= X0]
cycles = max(len(stops[c]) for c in measured)
lags = sorted(min(u - t for u in stops[c - DX] if 30 < u - t <= 250)
              for c in measured for t in stops[c]
              if any(30 < u - t <= 250 for u in stops[c - DX]))
speed = -DX * CELL / 1000.0 / (lags[len(lags) // 2] / 3600.0) if lags else 0.0
print(cycles, len(lags), round(speed, 1))
EOF
    assert_success
    read -r cycles fronts speed <<< "$output"
    echo "# most stop-and-go cycles in a cell $cycles, fronts $fronts, median speed $speed km/h" >&3
    [ "$cycles" -ge 2 ]
    [ "$fronts" -ge 3 ]
    awk -v v="$speed" 'BEGIN { exit !(v >= -25 && v <= -12) }'
}

@test "field.ini on SUMO: with no gate the sweep takes case none for the run without waves and does not run it again" {
    short=(--plant sumo --seed 4 --runs 1 --set duration_h=0.05 --set wave_start_max_h=0.05
        --set sweep.gap_km=0.5 --set sweep.cases=none,full --sumo-output fcd)
    "$CAVSIM" sweep scenarios/field.ini "${short[@]}" --out "$T/nogate.csv" 2>/dev/null
    "$CAVSIM" sweep scenarios/field.ini "${short[@]}" --set sumo_gate=1 --out "$T/gate.csv" 2>/dev/null
    # SUMO ran each case once without the gate, and the draw without waves beside them with it
    run ls "$T/nogate.sumo/G0.5_pp0.1_pa0.3_run0"
    assert_output $'full\nnone'
    run ls "$T/gate.sumo/G0.5_pp0.1_pa0.3_run0"
    assert_output $'full\nnone\nnowaves'
    # the gate's run without waves is the gateless case none, vehicle for vehicle
    # (field.ini's first test): the one TTS reached two ways
    run "$PYTHON" -c 'import csv,sys
a = list(csv.DictReader(open(sys.argv[1]))); b = list(csv.DictReader(open(sys.argv[2])))
none = a[0]["tts_veh_h"]
print(a[0]["case"], [r["tts_free_veh_h"] == none for r in a + b], float(b[0]["tts_veh_h"]) > float(none))' \
        "$T/nogate.csv" "$T/gate.csv"
    assert_output "none [True, True, True, True] True"
}
