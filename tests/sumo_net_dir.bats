#!/usr/bin/env bats
# sumo_net_dir.bats - --sumo-net-dir DIR: a SUMO run from any working
# directory takes the default network from DIR (an install's
# share/cavsim/sumo), builds the network of another road length beside it
# there (not under the working directory), and a params.ini naming the
# directory is refused as every path option is (README, Trust).
load helper

@test "--sumo-net-dir: the network from DIR, the 2 km variant built in DIR, nothing in the cwd" {
    mkdir -p "$T/net" "$T/cwd"
    cp build/sumo/freeway.net.xml build/sumo/vtypes.add.xml "$T/net/"
    cd "$T/cwd"
    run "$CAVSIM" run "$ROOT/scenarios/short.ini" --plant sumo --sumo-net-dir "$T/net" \
        --set duration_h=0.05 --set wave_start_max_h=0.05 --case none --out "$T/cwd/out"
    assert_success
    [ -f "$T/net/freeway_2000m.net.xml" ]   # short.ini's 2 km road, built beside DIR's network
    [ ! -e "$T/cwd/build" ]
    grep -qx "#@run sumo-net-dir = $T/net" "$T/cwd/out/params.ini"
}

@test "--sumo-net-dir: without the flag the same run from that cwd finds no network" {
    mkdir -p "$T/cwd"
    cd "$T/cwd"
    run "$CAVSIM" run "$ROOT/scenarios/short.ini" --plant sumo --set duration_h=0.05 \
        --set wave_start_max_h=0.05 --case none --out "$T/cwd/out"
    assert_failure 1
    assert_output --partial "build/sumo/freeway.net.xml: sumo-net: cannot read the SUMO network"
}

@test "--sumo-net-dir from a params.ini is refused, as a path" {
    mkdir -p "$T/net"
    cp build/sumo/freeway.net.xml build/sumo/vtypes.add.xml "$T/net/"
    run "$CAVSIM" run scenarios/short.ini --plant sumo --sumo-net-dir "$T/net" \
        --set duration_h=0.05 --set wave_start_max_h=0.05 --case none --out "$T/a"
    assert_success
    run "$CAVSIM" run "$T/a/params.ini" --out "$T/b"
    assert_failure 2
    assert_output --partial "sumo-net-dir: not applied: a file may not start a program"
}
