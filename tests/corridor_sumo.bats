# corridor_sumo.bats - the shipped corridors on real SUMO (docs/CORRIDOR.md,
# "On SUMO"): both run with `cavsim run --plant sumo` in case none and
# adaptive; the network they run on has each section's lanes, the
# acceleration lane and the ramps, worked out here from the scenario's keys
# (its cache name too), not read back from a run; the paper's road still
# runs on freeway.net.xml and makes no corridor network.  The exact vehicle
# accounting and the on-ramp's flow against its demand are checked step by
# step in tests/test_sumo_corridor.c (they need the plant's ramp counts).
load helper

NET_DIR=${BUILD:-build}/sumo

# 0.2 h (was 0.7: 12 SUMO runs, the slowest file of make test), the waves
# within its first 0.1 h, and the on-ramp's three demand blocks (1200, 1800,
# 1200 veh/h) from 0, 0.07 and 0.14 h instead of 0, 0.25 and 0.6 (a block
# must start within the run), in a copy of the scenario (a --set list would
# put commas in summary.csv's overrides field); no demand key is a key of
# the network.  Nothing checked here grows with the length: the run's
# success and its summary row; veh_in and veh_out > 0 (the road starts
# filled, at q0/V, so vehicles leave from the first step); TTS above
# TTS_min = q0/V l t_sim, as the road starts at q0/V and SUMO's dense
# traffic is slower than V (docs/MODEL.md, "Why a second ratio"): TTS / t_sim
# is above q0/V l from the first minutes, a wave or not, and the waves and
# the on-ramp add to it; the network, built from the geometry keys alone.
setup_file() {
    local sc c
    sed 's/^onramp_t_h = 0, 0.25, 0.6$/onramp_t_h = 0, 0.07, 0.14/' scenarios/corridor_onramp.ini \
        > "$F/corridor_onramp.ini"
    cp scenarios/corridor_lanedrop.ini "$F/"
    for sc in onramp lanedrop; do
        for c in none adaptive; do
            record "${sc}_$c" "$CAVSIM" run "$F/corridor_$sc.ini" --plant sumo --case "$c" \
                --seed 3 --set duration_h=0.2 --set wave_start_max_h=0.1 --out "$F/${sc}_$c"
        done
    done
}

@test "both corridors run on SUMO, cases none and adaptive" {
    local sc c
    for sc in onramp lanedrop; do
        for c in none adaptive; do
            assert_recorded_status "${sc}_$c" 0
            run tail -n 1 "$F/${sc}_$c/summary.csv"
            assert_output --regexp "^corridor_$sc,sumo,$c,3,"
            # veh_in, veh_out (columns 17, 18) positive, TTS (9) above its minimum (10)
            run awk -F, 'NR == 2 && $17 > 0 && $18 > 0 && $9 > $10 { print "ok" }' \
                "$F/${sc}_$c/summary.csv"
            assert_output ok
        done
    done
}

# The layout from the keys of params.ini: cuts at the section starts, at
# each on-ramp's cell's upstream edge (and 200 m on, where its acceleration
# lane ends, unless a cut comes first), at each off-ramp's cell's
# downstream edge; the cache name is FNV-1a of the geometry keys.
layout_py='
import configparser, math, sys
c = configparser.ConfigParser(inline_comment_prefixes=(";",))
c.read(sys.argv[1])
g = lambda s, k: [float(x) for x in c.get(s, k, fallback="").split(",") if x.strip()]
road = float(c["road"]["road_km"]); cell = float(c["road"]["cell_km"])
ref = int(c["corridor"]["lanes_ref"])
sec, lanes = g("corridor", "section_km"), g("corridor", "section_lanes")
on, off = g("corridor", "onramp_km"), g("corridor", "offramp_km")
h = 14695981039346656037
def fnv(h, s):
    for b in s.encode():
        h = ((h ^ b) * 1099511628211) % 2**64
    return h
h = fnv(h, "corridor-net 1 %.17g %.17g %d;" % (road, cell, ref))
for k, v in (("section_km", sec), ("section_lanes", lanes), ("onramp_km", on), ("offramp_km", off)):
    h = fnv(h, k + "".join(" %.17g" % x for x in v) + ";")
L = road * 1000; cm = cell * 1000
merge = [math.floor(x / cell + 1e-9) * cm for x in on]
div = [(math.floor(x / cell + 1e-9) + 1) * cm for x in off]
cuts = sorted(set([0.0] + [x * 1000 for x in sec] + merge + div))
for m in merge:
    nxt = min([x for x in cuts if x > m + 0.01] + [L])
    if m + 200 < nxt - 0.01:
        cuts = sorted(set(cuts + [m + 200]))
def lanes_at(x):
    return int([n for s, n in zip(sec, lanes) if s * 1000 <= x + 0.01][-1])
print("net corridor_%016x.net.xml" % h)
for k, x0 in enumerate(cuts):
    acc = 1 if any(abs(x0 - m) < 0.01 for m in merge) else 0
    x1 = cuts[k + 1] if k + 1 < len(cuts) else L
    print("edge m%d %d %.2f %d" % (k, lanes_at(x0) + acc, x1 - x0, acc))
last = lanes_at(cuts[-1])
print("edge gate %d" % last); print("edge exit %d" % last)
for r, m in enumerate(merge):
    print("edge on%d 1" % r); print("join on%d m%d" % (r, cuts.index(m)))
for j, x in enumerate(div):
    print("edge off%d 1" % j); print("leave off%d m%d" % (j, cuts.index(x) - 1))
'

# check NET SPEC: every edge of SPEC has its lanes in NET (and no more), the
# pieces their lengths, the acceleration lane, each ramp its connection.
check_net() {
    "$PYTHON" - "$1" "$2" <<'EOF'
import re, sys
net = open(sys.argv[1]).read()
bad = 0
for line in open(sys.argv[2]).read().split("\n")[1:]:
    w = line.split()
    if not w:
        continue
    if w[0] == "edge":
        e, n = w[1], int(w[2])
        got = re.findall(r'<lane id="%s_(\d+)"[^>]*length="([\d.]+)"' % e, net)
        if len(got) != n:
            print("edge %s: %d lanes, expected %d" % (e, len(got), n)); bad += 1
        if len(w) > 3 and abs(float(got[0][1]) - float(w[3])) > 0.01:
            print("edge %s: %s m, expected %s" % (e, got[0][1], w[3])); bad += 1
        if len(w) > 4 and ('<lane id="%s_0"' % e in net) and \
                (int(w[4]) == 1) != bool(re.search(r'<lane id="%s_0"[^>]*acceleration="1"' % e, net)):
            print("edge %s: acceleration lane wrong" % e); bad += 1
    elif w[0] == "join" and '<connection from="%s" to="%s" fromLane="0" toLane="0"' % (w[1], w[2]) not in net:
        print("no connection %s -> %s lane 0" % (w[1], w[2])); bad += 1
    elif w[0] == "leave" and '<connection from="%s" to="%s" fromLane="0" toLane="0"' % (w[2], w[1]) not in net:
        print("no connection %s -> %s" % (w[2], w[1])); bad += 1
print("bad", bad)
EOF
}

@test "each corridor's network has its sections' lanes and its ramps, from the keys" {
    local sc
    for sc in onramp lanedrop; do
        "$PYTHON" -c "$layout_py" "$F/${sc}_none/params.ini" > "$T/$sc.spec"
        local net
        net=$NET_DIR/$(head -n 1 "$T/$sc.spec" | cut -d' ' -f2)
        [ -s "$net" ] || fail "$net is not there"
        run check_net "$net" "$T/$sc.spec"
        assert_output "bad 0"
    done
    # the hand-worked cases: on-ramp 3 lanes, 4 on its acceleration piece;
    # lane drop 3 then 2 lanes
    grep -q '^edge m2 4 200.00 1$' "$T/onramp.spec"
    grep -q '^edge m1 2 2000.00 0$' "$T/lanedrop.spec"
    grep -q '^leave off0 m0$' "$T/onramp.spec"
}

@test "the paper's road still runs on freeway.net.xml and makes no corridor network" {
    ls "$NET_DIR"/corridor_*.net.xml 2>/dev/null | sort > "$T/before"
    "$CAVSIM" run scenarios/sumo_fit.ini --plant sumo --case none --seed 30 --set duration_h=0.05 \
        --set wave_start_max_h=0.02 --out "$T/paper" > /dev/null
    ls "$NET_DIR"/corridor_*.net.xml 2>/dev/null | sort > "$T/after"
    assert_same "$T/before" "$T/after"
    # a corridor network named for the wrong road is refused, not run
    run "$CAVSIM" run scenarios/corridor_onramp.ini --plant sumo --case none \
        --sumo-net "$NET_DIR/freeway.net.xml" --out "$T/wrong"
    assert_failure
    assert_output --partial "m0"
    assert_lines_count <(echo "$output") 1
}

@test "on the lane-drop corridor arrivals use the lane that ends, so the drop merges" {
    # SUMO's departLane "best" would keep the left lane of the 3-lane piece
    # m0 (m0_2, which ends at the drop) nearly empty from the entry on: the
    # drop would never merge.  Entering on the emptiest lane, the arrivals
    # (ids h*) spend at least a tenth of their time on m0 in that lane.
    "$CAVSIM" run scenarios/corridor_lanedrop.ini --plant sumo --case none --seed 11 \
        --set duration_h=0.1 --set wave_start_max_h=0.05 --sumo-output fcd --out "$T/ld" > /dev/null
    grep -o 'id="h[0-9]*"[^/]*lane="m0_[0-9]"' "$T/ld/sumo/none/fcd.xml" |
        grep -o 'm0_[0-9]' | sort | uniq -c > "$T/lanes"
    run awk '{ n[$2] = $1; all += $1 } END { print (all > 0 && n["m0_2"] >= 0.1 * all) ? "used" : "empty" }' "$T/lanes"
    assert_output used
}
