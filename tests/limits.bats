#!/usr/bin/env bats
# limits.bats - sizes a careless or hostile scenario can ask for, refused
# before anything is allocated or written, and the command line's faults:
#  - a gap_km that would draw more than PARAMS_MAX_CAVS CAVs (from a file,
#    --set or sweep.gap_km) is refused at once, naming the expected count,
#    under a memory limit far below what the run would take.
load helper

S=scenarios/short.ini

# under_memory KB COMMAND...: run COMMAND with its address space capped at
# KB (ulimit -v, in a subshell), unless cavsim is built with AddressSanitizer,
# which reserves terabytes of address space up front: then with no cap (the
# refusal and its message are still checked).
under_memory() {
    local kb=$1
    shift
    if ldd "$CAVSIM" 2> /dev/null | grep -q libasan; then kb=unlimited; fi
    run sh -c 'ulimit -v "$0" && exec "$@"' "$kb" "$@"
}

@test "limits: a gap_km of 1e-9 km is refused up front, naming the CAVs it would draw" {
    under_memory 200000 "$CAVSIM" run "$S" --case full --set gap_km=1e-9 --out "$T/r"
    assert_failure 2
    assert_output "cavsim: --set: gap_km: G = 1e-09 km: a run expects (l + V t_sim)/G = 2.2e+10 CAVs, more than 1000000 (set: gap_km: --set, road_km: scenarios/short.ini:9, v_kmh: default, duration_h: scenarios/short.ini:13)"
    [ ! -e "$T/r" ]
}

@test "limits: the CAV cap holds for a scenario file's gap_km and for sweep.gap_km" {
    { cat "$S"; printf '[cavs]\ngap_km = 1e-5\n'; } > "$T/g.ini"
    under_memory 200000 "$CAVSIM" run "$T/g.ini" --out "$T/r"
    assert_failure 2
    assert_output --regexp "^cavsim: $T/g.ini:[0-9]+: gap_km: G = 1e-05 km: a run expects .* = 2.2e\+06 CAVs, more than 1000000 "
    under_memory 200000 "$CAVSIM" sweep "$S" --set sweep.gap_km=0.5,1e-9 --out "$T/s.csv"
    assert_failure 2
    assert_output --regexp "^cavsim: --set: sweep.gap_km: G = 1e-09 km: .* 2.2e\+10 CAVs"
    [ ! -e "$T/r" ] && [ ! -e "$T/s.csv" ] && [ ! -e "$T/s.csv.meta" ]
}

@test "limits: a G whose count is just under the cap runs (2 km + 20 km over 0.2 h at G = 2.3e-5 km: 956522 CAVs)" {
    run "$CAVSIM" run "$S" --case none --set gap_km=2.3e-5 --set max_output_mb=1 --out "$T/r"
    # the per-step tables pass 1 MB and stop the run (exit 1), so it ran
    assert_failure 1
    refute_output --partial "CAVs"
}
