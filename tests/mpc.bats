# mpc.bats - the predictive controller from the command line: its keys,
# `cavsim forecast`'s rows and refusal, and summarize's share of the
# achievable, recomputed here from the sweep's own rows.
load helper

@test "mpc's keys are listed and checked" {
    run "$CAVSIM" run --keys
    assert_success
    assert_output --partial "[mpc]      horizon_s"
    run "$CAVSIM" run scenarios/short.ini --controller mpc --set mpc_hold1_kmh=120 --out "$T/r"
    assert_failure 2
    assert_output --partial "mpc_hold1_kmh (120) must be below V"
    [ ! -e "$T/r" ]
    run "$CAVSIM" run scenarios/short.ini --controller mpc --set mpc_law1_u_min_kmh=120 --out "$T/r"
    assert_failure 2
    assert_output --partial "mpc_law1_u_min_kmh (120) must be at most V"
    run "$CAVSIM" run scenarios/short.ini --controller mpc --set mpc_law2_sigma_b=45 --out "$T/r"
    assert_failure 2
    assert_output --partial "mpc_law2_sigma_b (45) must be below sigma"
    [ ! -e "$T/r" ]
}

@test "forecast: a row per draw, case and lead; an existing FILE is refused untouched" {
    run "$CAVSIM" forecast scenarios/paper.ini --runs 2 --seed 11 --out "$T/fc.csv"
    assert_success
    assert_line --regexp '^forecast: 6/6 jobs, .*, ETA 0s$' # progress on stderr: 2 draws x 3 cases
    [ "$(head -1 "$T/fc.csv")" = "plant,run,seed,case,lead_min,origins,rmse_vehkm,tts_pred_veh_h,tts_plant_veh_h,tts_abs_err_veh_h" ]
    [ "$(tail -n +2 "$T/fc.csv" | wc -l)" -eq 24 ] # 2 draws x 3 cases x 4 leads
    [ "$(cut -d, -f5 "$T/fc.csv" | tail -n +2 | sort -un | tr '\n' ' ')" = "1 5 10 20 " ]
    cp "$T/fc.csv" "$T/before.csv"
    run "$CAVSIM" forecast scenarios/paper.ini --runs 1 --out "$T/fc.csv"
    assert_failure 2
    assert_output --partial "fc.csv: --out: exists"
    assert_same "$T/before.csv" "$T/fc.csv"
}

@test "summarize: the share of the achievable is the median of the rows' own shares" {
    "$CAVSIM" sweep scenarios/paper.ini --runs 3 --jobs 2 --quiet --set sweep.gap_km=0.5 \
        --set sweep.p_probe=0.1 --set sweep.cases=none,full \
        --set sweep.controller=paper,oracle --out "$T/s.csv" >/dev/null
    run "$CAVSIM" summarize "$T/s.csv"
    assert_success
    assert_output --partial "share of the achievable"
    got=$(echo "$output" | awk '$4 == "paper" && $5 == "full" {print $6}')
    want=$("$PYTHON" -c 'import csv,sys,statistics
rows = list(csv.DictReader(open(sys.argv[1])))
tts = {(r["run"], r["controller"], r["case"]): float(r["tts_veh_h"]) for r in rows}
s = []
for run in sorted({r["run"] for r in rows}):
    none, best = tts[(run, "paper", "none")], tts[(run, "oracle", "full")]
    if none - best >= 1.0:
        s.append((none - tts[(run, "paper", "full")]) / (none - best))
print(f"{statistics.median(s):6.3f}".strip())' "$T/s.csv")
    [ -n "$got" ]
    [ "$got" = "$want" ]
    # without the oracle's rows of case full (a case it was not run in): said so, not a NaN
    awk -F, 'NR == 1 || !($NF == "oracle" && $7 == "full")' "$T/s.csv" >"$T/no_full.csv"
    run "$CAVSIM" summarize "$T/no_full.csv"
    assert_success
    assert_line --regexp '^  ctm +0\.50 +0\.10 +paper +full +no oracle row of this case$'
    refute_output --partial "nan"
}
