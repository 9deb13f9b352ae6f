#!/usr/bin/env bats
# limits.bats - sizes a careless or hostile scenario can ask for, refused
# before anything is allocated or written, and the command line's faults:
#  - a gap_km that would draw more than PARAMS_MAX_CAVS CAVs (from a file,
#    --set or sweep.gap_km) is refused at once, naming the expected count,
#    under a memory limit far below what the run would take;
#  - a sweep is estimated before anything is allocated or written (rows, MB
#    on disk, MB of memory; on its first progress line) and refused past
#    --max-sweep-mb (default 4096), which only the command line sets: a
#    sweep of 10^9 jobs is refused at once under a 200 MB memory limit;
#  - --seed 2^64 - 1, which the library reserves, is refused.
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

# a grid of 32 x 32 values (G 0.5 .. 3.6, p_p 0.01 .. 0.32, p_a 0)
BIG_GRID=(--set "sweep.gap_km=$(seq -s, 0.5 0.1 3.6)" --set "sweep.p_probe=$(seq -s, 0.01 0.01 0.32)"
    --set sweep.p_actuator=0)

@test "limits: a sweep of 1.024e9 jobs is refused before its first allocation, with its estimate" {
    # 32 x 32 x 10^6 runs = 1.024e9 jobs x 5 cases = 5.12e9 rows x 180 bytes
    # = 9.22e5 MB; 4 bytes a job = 4096 MB of memory
    under_memory 200000 "$CAVSIM" sweep "$S" "${BIG_GRID[@]}" --runs 1000000 --out "$T/big.csv"
    assert_failure 2
    assert_output "cavsim: $S: runs: 1024000000 jobs x 5 cases = 5.12e+09 rows, ~9.22e+05 MB on disk and ~4.1e+03 MB of memory before the first job: more than 4096 MB (--max-sweep-mb on the command line raises it; or fewer runs, grid values, or a --shard)"
    [ ! -e "$T/big.csv" ] && [ ! -e "$T/big.csv.meta" ] && [ ! -e "$T/big.csv.lock" ]
    # 8 x 8 x 10^6 = 6.4e7 jobs: 3.2e8 rows, 57.6 GB, refused too
    run "$CAVSIM" sweep "$S" --set sweep.gap_km=0.5,1,1.5,2,2.5,3,3.5,4 \
        --set sweep.p_probe=0.1,0.2,0.3,0.4,0.5,0.6,0.65,0.7 --runs 1000000 --out "$T/big.csv"
    assert_failure 2
    assert_output --partial "64000000 jobs x 5 cases = 3.2e+08 rows, ~5.76e+04 MB on disk"
    # the command line raises the limit: it starts (the test hook stops it in its first job)
    run "$CAVSIM" sweep "$S" --set sweep.gap_km=0.5,1,1.5,2,2.5,3,3.5,4 \
        --set sweep.p_probe=0.1,0.2,0.3,0.4,0.5,0.6,0.65,0.7 --runs 1000000 --jobs 1 \
        --max-sweep-mb 60000 --stop-after-jobs 0 --out "$T/big.csv"
    assert_failure 99
    assert_line --index 0 --partial "64000000 to run on 1 worker; estimated 3.2e+08 rows, ~5.76e+04 MB on disk, ~256 MB of memory"
    head -n 1 "$T/big.csv" | grep -q '^plant,G_km,'
}

@test "limits: the estimate is on the first progress line, and --max-sweep-mb lowers the limit" {
    # short.ini: 2 x 2 x 1 grid x 3 runs = 12 jobs x 5 cases = 60 rows x 180
    # bytes = 0.0108 MB; 12 x 4 bytes = 4.8e-05 MB of memory
    run "$CAVSIM" sweep "$S" --jobs 1 --max-sweep-mb 0.01 --out "$T/s.csv"
    assert_failure 2
    assert_output --partial "12 jobs x 5 cases = 60 rows, ~0.0108 MB on disk and ~4.8e-05 MB of memory before the first job: more than 0.01 MB"
    [ ! -e "$T/s.csv" ]
    run "$CAVSIM" sweep "$S" --jobs 1 --max-sweep-mb 0.011 --out "$T/s.csv"
    assert_success
    assert_line --index 0 "sweep: 12 jobs x 5 cases (shard 1/1), 0 already in $T/s.csv, 12 to run on 1 worker; estimated 60 rows, ~0.0108 MB on disk, ~4.8e-05 MB of memory"
    assert_lines_count "$T/s.csv" 61
    # 20 runs of a 32 x 32 grid: 20480 jobs, 102400 rows, 18.4 MB: over 10, under 20
    run "$CAVSIM" sweep "$S" "${BIG_GRID[@]}" --runs 20 --max-sweep-mb 10 --out "$T/b.csv"
    assert_failure 2
    assert_output --partial "20480 jobs x 5 cases = 1.02e+05 rows, ~18.4 MB on disk"
    run "$CAVSIM" sweep "$S" --max-sweep-mb 0 --out "$T/z.csv"
    assert_failure 2
    assert_output "cavsim: sweep: --max-sweep-mb: expected a positive number of MB, got '0'"
}

@test "limits: a file cannot raise the sweep limit: no key sets it" {
    run "$CAVSIM" sweep "$S" --set max_sweep_mb=1e9 --out "$T/s.csv"
    assert_failure 2
    assert_output --partial "max_sweep_mb: unknown key"
    { cat "$S"; printf '[run]\nmax_sweep_mb = 1e9\n'; } > "$T/k.ini"
    run "$CAVSIM" sweep "$T/k.ini" --out "$T/s.csv"
    assert_failure 2
    assert_output --regexp "k.ini:[0-9]+: max_sweep_mb: unknown key"
    [ ! -e "$T/s.csv" ]
}

@test "limits: --seed 2^64 - 1 is refused (the library reserves it), 2^64 - 2 runs" {
    for cmd in run sweep; do
        run "$CAVSIM" "$cmd" "$S" --seed 18446744073709551615 --out "$T/$cmd"
        assert_failure 2
        assert_output "cavsim: --set: seed: seed (18446744073709551615) must be at most 2^64 - 2 (2^64 - 1 is reserved)"
        [ ! -e "$T/$cmd" ]
    done
    sed 's/^seed = 7$/seed = 18446744073709551615/' "$S" > "$T/s.ini"
    run "$CAVSIM" run "$T/s.ini" --out "$T/f"
    assert_failure 2
    assert_output --regexp "^cavsim: $T/s.ini:[0-9]+: seed: seed \(18446744073709551615\) must be at most"
    run "$CAVSIM" run "$S" --seed 18446744073709551614 --out "$T/ok"
    assert_success
    grep -q '^seed = 18446744073709551614' "$T/ok/params.ini"
}
