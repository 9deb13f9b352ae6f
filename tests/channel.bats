# channel.bats - the sensing channel and the EnKF from the command line:
# zero keys change no output, a k-step latency delays every measurement by
# exactly k T, a sweep over the channel has its columns and its groups,
# and bad values are refused with one line.
load helper

# The files of a run directory that do not record provenance or timing
# (params.ini and summary.csv carry the overrides, the commit and wall_s).
same_run_files() {
    for f in density.csv estimate.csv cavs.csv waves.csv; do
        cmp "$1/$f" "$2/$f"
    done
}

# summary.csv without the columns that differ by construction
# (overrides, wall_s, cavsim_version).
summary_metrics() {
    "$PYTHON" -c 'import csv,sys
r = next(csv.DictReader(open(sys.argv[1])))
for k in ("overrides", "wall_s", "cavsim_version"): r.pop(k)
print(r)' "$1"
}

@test "every channel key at 0 gives the outputs of no key at all" {
    "$CAVSIM" run scenarios/short.ini --case adaptive --seed 4 --out "$T/plain" >/dev/null
    "$CAVSIM" run scenarios/short.ini --case adaptive --seed 4 --out "$T/zero" \
        --set noise=0 --set noise_abs_vehkm=0 --set count_noise=0 --set p_loss=0 \
        --set ge_p_gb=0 --set latency_steps=0 --set trigger_margin=0 --set trigger_steps=0 \
        --observer paper >/dev/null
    same_run_files "$T/plain" "$T/zero"
    [ "$(summary_metrics "$T/plain/summary.csv")" = "$(summary_metrics "$T/zero/summary.csv")" ]
    # params.ini: the same keys and values (no [sensing] or [estimator] section)
    run grep -c '^\[sensing\]\|^\[estimator\]' "$T/zero/params.ini"
    assert_output 0
    diff <(grep -v '^;\|^#' "$T/plain/params.ini") <(grep -v '^;\|^#' "$T/zero/params.ini")
}

@test "a channel that changes no value runs its stage and gives the same files" {
    "$CAVSIM" run scenarios/short.ini --case full --seed 4 --out "$T/plain" >/dev/null
    "$CAVSIM" run scenarios/short.ini --case full --seed 4 --set noise=1e-300 --out "$T/tiny" >/dev/null
    same_run_files "$T/plain" "$T/tiny"
    grep -q '^noise = 1e-300$' "$T/tiny/params.ini"
}

@test "latency_steps = k: the estimate at t is the density measured at t - kT" {
    "$CAVSIM" run scenarios/short.ini --case full --seed 2 --set latency_steps=3 --out "$T/k3" >/dev/null
    run "$PYTHON" - "$T/k3" <<'EOF'
import csv, sys
d = sys.argv[1]
T = float(next(l for l in open(d + "/params.ini") if l.startswith("step_s")).split("=")[1])
rho = {(round(float(r["t_s"]) / T), int(r["cell"])): r["rho_veh_per_km"]
       for r in csv.DictReader(open(d + "/density.csv"))}
est = {(round(float(r["t_s"]) / T), int(r["cell"])): r["rho_hat"]
       for r in csv.DictReader(open(d + "/estimate.csv"))}
steps = max(s for s, _ in est) + 1
bad = [(s, c) for (s, c), v in est.items() if s >= 3 and v != rho[(s - 3, c)]]
moved = sum(1 for (s, c), v in est.items() if s >= 4 and rho[(s - 3, c)] != rho[(s - 4, c)])
cells = max(c for _, c in est) + 1
print(len(est), steps * cells, len(bad), moved)
EOF
    assert_success
    read -r n want bad moved <<<"$output"
    [ "$bad" -eq 0 ]          # every cell, every step from 3 on: rho(t - 3T) exactly
    [ "$moved" -gt 1000 ]     # and the density does change from step to step
    [ "$n" -eq "$want" ]      # every step and cell is there
}

@test "a sweep over the channel has its columns, its points and its groups" {
    run "$CAVSIM" sweep scenarios/short.ini --quiet --jobs 2 --runs 2 \
        --set sweep.gap_km=0.5 --set sweep.p_probe=0.1 --set cases=none,predefined \
        --set sweep.noise=0,0.2 --set sweep.p_loss=0,0.5 --set sweep.observer=paper,enkf \
        --out "$T/ch.csv"
    assert_success
    head -1 "$T/ch.csv" | grep -q ',wall_s,noise,p_loss,latency_steps,observer$'
    # 2 runs x (2 noise x 2 loss x 2 observers) x 2 cases
    [ "$(tail -n +2 "$T/ch.csv" | wc -l)" -eq 32 ]
    # the channel columns are the last four
    [ "$(awk -F, 'NR > 1 { print $(NF-3), $(NF-2), $(NF-1), $NF }' "$T/ch.csv" | sort -u | wc -l)" -eq 8 ]
    # resuming adds nothing
    run "$CAVSIM" sweep scenarios/short.ini --jobs 2 --runs 2 \
        --set sweep.gap_km=0.5 --set sweep.p_probe=0.1 --set cases=none,predefined \
        --set sweep.noise=0,0.2 --set sweep.p_loss=0,0.5 --set sweep.observer=paper,enkf \
        --out "$T/ch.csv"
    assert_success
    assert_output --partial "16 already in"
    [ "$(tail -n +2 "$T/ch.csv" | wc -l)" -eq 32 ]
    # summarize: one group per (point, case), runs 2 each, with the median RMSE
    run "$CAVSIM" summarize "$T/ch.csv" --csv
    assert_success
    [ "${#lines[@]}" -eq 17 ]
    assert_line --index 0 --partial ',noise,p_loss,latency_steps,observer,median_rmse'
    assert_line --partial 'predefined,2,'
    # the none rows of a draw are the same at every point (no sensing, no command)
    [ "$(awk -F, '$7 == "none" && $NF == "paper" {print $5, $8}' "$T/ch.csv" | sort -u | wc -l)" -eq 2 ]
}

@test "shards of a channel sweep merge into the whole sweep" {
    args="--quiet --jobs 1 --runs 2 --set sweep.gap_km=0.5 --set sweep.p_probe=0.1 --set cases=none,predefined --set sweep.latency_steps=0,2"
    "$CAVSIM" sweep scenarios/short.ini $args --out "$T/all.csv"
    "$CAVSIM" sweep scenarios/short.ini $args --shard 1/2 --out "$T/p1.csv"
    "$CAVSIM" sweep scenarios/short.ini $args --shard 2/2 --out "$T/p2.csv"
    "$CAVSIM" merge "$T/m.csv" "$T/p1.csv" "$T/p2.csv"
    # every column but wall_s (the fifth from the end)
    drop_wall() { awk -F, -v OFS=, '{ $(NF-4) = ""; print }' "$1" | sort; }
    diff <(drop_wall "$T/all.csv") <(drop_wall "$T/m.csv")
    run "$CAVSIM" merge "$T/twice.csv" "$T/p1.csv" "$T/p1.csv"
    assert_failure 2
}

@test "a plain sweep keeps the header without channel columns" {
    "$CAVSIM" sweep scenarios/short.ini --quiet --jobs 1 --runs 1 --set sweep.gap_km=0.5 \
        --set sweep.p_probe=0.1 --out "$T/plain.csv"
    run head -1 "$T/plain.csv"
    assert_output --regexp ',wall_s$'
}

@test "bad channel and observer values are refused with one line" {
    run "$CAVSIM" run scenarios/short.ini --observer kalman --out "$T/x"
    assert_failure 2
    assert_output --partial "observer"
    [ "${#lines[@]}" -eq 1 ]
    run "$CAVSIM" run scenarios/short.ini --set p_loss=1.5 --out "$T/x"
    assert_failure 2
    assert_output --partial "p_loss"
    run "$CAVSIM" sweep scenarios/short.ini --set sweep.latency_steps=1.5 --out "$T/x.csv"
    assert_failure 2
    assert_output --partial "sweep.latency_steps"
    run "$CAVSIM" sweep scenarios/short.ini --set sweep.observer=paper,paper --out "$T/x.csv"
    assert_failure 2
    assert_output --partial "listed twice"
    printf '[sensing]\nlatency_steps = -1\n' > "$T/bad.ini"
    run "$CAVSIM" run "$T/bad.ini" --out "$T/x"
    assert_failure 2
    assert_output --partial "bad.ini:2: latency_steps"
}

@test "fig_channel draws a channel sweep and refuses a plain one" {
    "$CAVSIM" sweep scenarios/short.ini --quiet --jobs 1 --runs 2 --set sweep.gap_km=0.5 \
        --set sweep.p_probe=0.1 --set cases=none,adaptive --set sweep.noise=0,0.3 \
        --set sweep.observer=paper,enkf --out "$T/ch.csv"
    MPLBACKEND=Agg run "$PYTHON" analysis/fig_channel.py "$T/ch.csv" "$T/ch.png"
    assert_success
    run "$PYTHON" -c 'import sys, struct
b = open(sys.argv[1], "rb").read(24)
assert b[:8] == b"\x89PNG\r\n\x1a\n"
print(*struct.unpack(">II", b[16:24]))' "$T/ch.png"
    assert_output "1200 1000"
    "$CAVSIM" sweep scenarios/short.ini --quiet --jobs 1 --runs 1 --set sweep.gap_km=0.5 \
        --set sweep.p_probe=0.1 --set cases=none,adaptive --out "$T/plain.csv"
    run "$PYTHON" analysis/fig_channel.py "$T/plain.csv" "$T/x.png"
    assert_failure 2
    assert_output --partial "missing column 'noise'"
    [ "${#lines[@]}" -eq 1 ]
}
