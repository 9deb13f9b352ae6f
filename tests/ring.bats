#!/usr/bin/env bats
# ring.bats - cavsim ring on real SUMO (libsumo): the ring of Sugiyama et al.
# (2008) and Stern et al. (2018), 22 vehicles on a 260 m loop, EIDM drivers.
#  - all human, a stop-and-go wave forms by itself: the speed standard
#    deviation over all vehicles and times (600-1200 s) is above 2 m/s.  Why 2:
#    a flow without a wave only jitters (Krauss with sigma 0.9 gives 0.09 m/s,
#    IDM 0.00, docs/RESULTS.md), while 2 m/s is a speed swinging by at least
#    +-2.8 m/s (a sinusoid's amplitude is sqrt(2) sd) about a mean near 6.5 m/s,
#    over 40 % of it: a wave, not noise (Stern's human runs: about 3.3-3.9 m/s);
#  - vehicle 0 under FollowerStopper, and under PI with saturation, from 300 s:
#    the standard deviation at least halved, less fuel per km, no collision,
#    no emergency stop;
#  - Krauss even with sigma 0.9 forms no wave (why the ring uses EIDM);
#  - the same seed gives the same steps.csv, byte for byte; the table's shape;
#  - bad input exits 2 with one line, and leaves the output directory alone;
#  - the freeway: followerstopper runs on the SUMO plant, is refused on the CTM;
#  - SIGINT or SIGTERM mid-run: exit 130 or 143, no temporary left, an earlier
#    output as it was, the same command then runs; a SIGKILLed ring's
#    temporaries are removed by the next ring into DIR; a second ring into a
#    DIR one is running into is refused.
load helper

setup_file() {
    load helper
    for c in none followerstopper pi_sat; do
        record "$c" "$CAVSIM" ring --out "$F/ring/$c" --controller "$c" --seed 1
    done
    record krauss "$CAVSIM" ring --out "$F/krauss" --human krauss --duration 600 \
        --control-from 600 --measure-from 300
    record short1 "$CAVSIM" ring --out "$F/short1" --controller pi_sat --duration 40 \
        --control-from 10 --measure-from 0 --seed 5
    record short2 "$CAVSIM" ring --out "$F/short2" --controller pi_sat --duration 40 \
        --control-from 10 --measure-from 0 --seed 5
}

# field NAME COLUMN: COLUMN of summary.csv's row of run NAME
field() {
    awk -F, -v col="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == col) k = i }
                         NR == 2 { print $k }' "$F/ring/$1/summary.csv"
}

@test "the three ring runs exit 0" {
    for c in none followerstopper pi_sat; do
        assert_recorded_status "$c" 0
        [ -f "$F/ring/$c/summary.csv" ] && [ -f "$F/ring/$c/steps.csv" ]
    done
}

@test "all human: a stop-and-go wave forms by itself (speed sd > 2 m/s)" {
    run awk -v s="$(field none speed_std_ms)" 'BEGIN { exit !(s > 2.0) }'
    assert_success
}

@test "FollowerStopper at least halves the speed spread and saves fuel, no collision" {
    local h c
    h=$(field none speed_std_ms)
    c=$(field followerstopper speed_std_ms)
    run awk -v h="$h" -v c="$c" 'BEGIN { exit !(c <= 0.5 * h) }'
    assert_success
    run awk -v h="$(field none fuel_g_km)" -v c="$(field followerstopper fuel_g_km)" \
        'BEGIN { exit !(c < h) }'
    assert_success
    [ "$(field followerstopper collisions)" = 0 ]
    [ "$(field followerstopper emergency_stops)" = 0 ]
}

@test "PI with saturation at least halves the speed spread and saves fuel, no collision" {
    run awk -v h="$(field none speed_std_ms)" -v c="$(field pi_sat speed_std_ms)" \
        'BEGIN { exit !(c <= 0.5 * h) }'
    assert_success
    run awk -v h="$(field none fuel_g_km)" -v c="$(field pi_sat fuel_g_km)" \
        'BEGIN { exit !(c < h) }'
    assert_success
    [ "$(field pi_sat collisions)" = 0 ]
    [ "$(field pi_sat emergency_stops)" = 0 ]
}

@test "Krauss with sigma 0.9 forms no wave on the ring (sd below 0.5 m/s)" {
    assert_recorded_status krauss 0
    run awk -F, 'NR == 2 { exit !($11 < 0.5) }' "$F/krauss/summary.csv"
    assert_success
}

@test "the same seed gives byte-identical steps; one row per vehicle and step" {
    assert_recorded_status short1 0
    assert_recorded_status short2 0
    assert_same "$F/short1/steps.csv" "$F/short2/steps.csv"
    run head -n 1 "$F/short1/steps.csv"
    assert_output "t_s,id,x_m,v_ms,a_ms2,fuel_mgs,u_ms"
    assert_lines_count "$F/short1/steps.csv" $((1 + 401 * 22))
    # positions on the loop; vehicle 0 commanded from 10 s on only
    run awk -F, 'NR > 1 && ($3 < 0 || $3 >= 260.28 || ($2 == 0) != ($7 != "") && $1 >= 10) ||
                 (NR > 1 && $1 < 10 && $7 != "")' "$F/short1/steps.csv"
    assert_output ""
}

@test "the summary records the parameters and the seed" {
    run head -n 1 "$F/short1/summary.csv"
    assert_output --partial "controller,human,vehicles,length_m,loop_m,step_s,duration_s"
    run awk -F, 'NR == 2 { print $1, $2, $3, $4, $6, $10, $18, $25 }' "$F/short1/summary.csv"
    assert_output "pi_sat eidm 22 260 0.1 5 7 38"
}

@test "bad input: exit 2, one line, the output directory left as it was" {
    mkdir "$T/other"
    echo keep > "$T/other/mine.txt"
    run "$CAVSIM" ring --out "$T/other" --duration 10
    assert_failure 2
    assert_output --regexp "^cavsim: .*mine.txt.*$"
    [ "$(cat "$T/other/mine.txt")" = keep ] && [ "$(ls "$T/other")" = mine.txt ]
    run "$CAVSIM" ring --out "$T/x" --controller paper --duration 10
    assert_failure 2
    assert_output --partial "none, followerstopper or pi_sat"
    [ ! -e "$T/x/steps.csv" ]
    run "$CAVSIM" ring --out "$T/x" --vehicles 40 --duration 10
    assert_failure 2
    assert_output --partial "do not fit"
    run "$CAVSIM" ring --out "$T/x" --duration abc
    assert_failure 2
    run "$CAVSIM" ring --duration 10
    assert_failure 2
    assert_output --partial "--out"
}

@test "another length is built with netconvert and driven" {
    mkdir -p "$T/net"
    run "$CAVSIM" ring --out "$T/l" --length 230 --vehicles 20 --duration 20 --sumo-net "$T/net/ring.net.xml"
    assert_failure 1 # no ring.rou.xml beside that network
    assert_output --partial "ring.rou.xml"
    cp build/sumo/ring.rou.xml "$T/net/"
    run "$CAVSIM" ring --out "$T/l" --length 230 --vehicles 20 --duration 20 --sumo-net "$T/net/ring.net.xml"
    assert_success
    [ -f "$T/net/ring_230.00m.net.xml" ]
    run awk -F, 'NR == 2 { exit !($5 > 229 && $5 < 231) }' "$T/l/summary.csv"
    assert_success
}

@test "the freeway: followerstopper runs on SUMO, is refused on the CTM in one line" {
    run "$CAVSIM" run scenarios/short.ini --controller followerstopper --case all --out "$T/ctm"
    assert_failure 2
    assert_output --regexp "^cavsim: controller: 'followerstopper' acts from each actuator's gap.*CTM.*$"
    [ -z "$(ls -A "$T/ctm" 2> /dev/null)" ] # refused before any file is written
    run "$CAVSIM" run scenarios/short.ini --plant sumo --controller followerstopper --case all \
        --out "$T/sumo"
    assert_success
    # actuators commanded at U = 7 m/s = 25.2 km/h where no leader is close
    run awk -F, '$3 == "actuator" && $6 == 25.2' "$T/sumo/cavs.csv"
    refute_output ""
}

@test "fig_ring.py draws the space-time figure of the three runs" {
    MPLBACKEND=Agg run "$PYTHON" analysis/fig_ring.py "$F/ring" "$T/fig_ring.png"
    assert_success
    [ -s "$T/fig_ring.png" ]
    run "$PYTHON" analysis/fig_ring.py "$T/nothing" "$T/f.png"
    assert_failure 2
}

# ring_killed SIG DIR: a 1200 s ring into DIR (holding an earlier output)
# sent SIG once its temporary steps file has grown; its exit status in $rc
ring_killed() {
    "$CAVSIM" ring --out "$2" > /dev/null 2> "$T/killed.err" &
    local pid=$! i=0
    while [ $i -lt 300 ]; do
        local t
        t=$(ls "$2" | grep '^steps\.csv\.tmp\.' || true)
        [ -n "$t" ] && [ "$(stat -c %s "$2/$t")" -gt 100000 ] && break
        sleep 0.1
        i=$((i + 1))
    done
    kill "-$1" "$pid"
    rc=0
    wait "$pid" || rc=$?
}

@test "SIGINT and SIGTERM mid-run: 128 + N, no temporary left, the old output as it was, re-runnable" {
    "$CAVSIM" ring --out "$T/r" --duration 20 > /dev/null
    local before
    before=$(cat "$T/r/steps.csv" "$T/r/summary.csv" | md5sum)
    for sig in INT:130 TERM:143; do
        ring_killed "${sig%%:*}" "$T/r"
        [ "$rc" -eq "${sig#*:}" ] || fail "SIG${sig%%:*}: exit $rc: $(cat "$T/killed.err")"
        assert_one_line "$T/killed.err" "^cavsim: $T/r: interrupted by signal [0-9]+ at [0-9.]+ s$"
        run ls "$T/r"
        assert_output "steps.csv
summary.csv"
        assert_equal "$(cat "$T/r/steps.csv" "$T/r/summary.csv" | md5sum)" "$before"
    done
    run "$CAVSIM" ring --out "$T/r" --duration 20
    assert_success
}

@test "a SIGKILLed ring's temporaries go with the next ring into DIR; a running ring's DIR is refused" {
    ring_killed KILL "$T/k"
    run sh -c "ls '$T/k' | grep -c '\.tmp\.'"
    assert_output 2 # steps and summary
    local stale
    stale=$(ls "$T/k" | grep '^summary\.csv\.tmp\.')
    "$CAVSIM" ring --out "$T/k" --duration 60 > /dev/null &
    local pid=$! i=0
    # the running ring's own temporary (the killed one's removed)
    while ! ls "$T/k" | grep '^summary\.csv\.tmp\.' | grep -qv "^$stale\$" && [ $i -lt 200 ]; do
        sleep 0.05
        i=$((i + 1))
    done
    [ ! -e "$T/k/$stale" ]
    run "$CAVSIM" ring --out "$T/k" --duration 20
    assert_failure 1
    assert_output "cavsim: $T/k: out: in use by another cavsim ring"
    wait "$pid"
    run ls "$T/k"
    assert_output "steps.csv
summary.csv"
}
