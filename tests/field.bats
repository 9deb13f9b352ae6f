#!/usr/bin/env bats
# field.bats - scenarios/field.ini on the CTM plant and its two SUMO keys:
# it loads and runs briefly, its params.ini redoes the run, sumo_gate and
# sumo_drivers are range-checked (a bad value is one line naming the key,
# from --set and from a file), they are written only when set (the paper's
# params.ini keeps no [sumo] section), and the CTM ignores them.
# tests/field_sumo.bats runs field.ini on SUMO (docs/SUMO.md, "field.ini").
load helper

@test "field.ini runs on the CTM for 6 minutes and its params.ini redoes the run" {
    run "$CAVSIM" run scenarios/field.ini --case adaptive --seed 3 --set duration_h=0.1 \
        --set wave_start_max_h=0.05 --out "$T/a"
    assert_success
    assert_output --partial "field ctm case=adaptive seed=3"
    [ -s "$T/a/summary.csv" ]
    grep -q '^\[sumo\]$' "$T/a/params.ini"
    grep -q '^sumo_gate = 0$' "$T/a/params.ini"
    grep -q '^sumo_drivers = field$' "$T/a/params.ini"
    grep -q '^onramp_km = 4.75$' "$T/a/params.ini"
    "$CAVSIM" run "$T/a/params.ini" --out "$T/b" >/dev/null
    for f in density.csv estimate.csv cavs.csv waves.csv; do
        assert_same "$T/a/$f" "$T/b/$f"
    done
    # the summary's results (its overrides, wall_s and version apart)
    diff <(cut -d, -f1-7,9-23 "$T/a/summary.csv") <(cut -d, -f1-7,9-23 "$T/b/summary.csv")
}

@test "field.ini on the CTM: its drawn waves enter and move upstream at the FD's lambda_d" {
    # the CTM makes no stop-and-go by itself: field.ini's waves are drawn,
    # 10 to 16 an hour, heads at -V (1 - alpha) sigma / (P - (1 - alpha) sigma)
    "$CAVSIM" run scenarios/field.ini --case none --seed 3 --set duration_h=0.3 \
        --set wave_start_max_h=0.2 --out "$T/w" >/dev/null
    run "$PYTHON" - "$T/w" <<'EOF'
import csv, sys
d = sys.argv[1]
p = {}
for line in open(d + "/params.ini"):
    if "=" in line and not line.startswith(";"):
        k, v = line.split("=", 1)
        p[k.strip()] = v.strip()
V, s, P, a = (float(p[k]) for k in ("v_kmh", "sigma", "p_jam", "alpha"))
lam = -V * (1 - a) * s / (P - (1 - a) * s)
heads = {}
for r in csv.DictReader(open(d + "/waves.csv")):
    if r["source"] == "plant" and r["head_km"]:
        heads.setdefault(r["wave"], []).append((float(r["t_s"]), float(r["head_km"])))
speeds = []
for pts in heads.values():
    inside = [(t, x) for t, x in pts if x < float(p["road_km"]) - 1e-9]
    if len(inside) > 20:
        (t0, x0), (t1, x1) = inside[0], inside[-1]
        speeds.append((x1 - x0) / (t1 - t0) * 3600)
print(len(heads), len(speeds), all(abs(v - lam) < 0.5 for v in speeds), round(lam, 2))
EOF
    assert_success
    read -r n_waves n_moving close lam <<< "$output"
    echo "# $n_waves waves, $n_moving followed, lambda_d $lam" >&3
    [ "$n_waves" -ge 10 ] && [ "$n_waves" -le 16 ]
    [ "$n_moving" -ge 1 ]
    [ "$close" = True ]
}

@test "sumo_gate and sumo_drivers are range-checked from --set, one line naming the key" {
    run "$CAVSIM" run scenarios/field.ini --set sumo_gate=2 --out "$T/x"
    assert_failure 2
    assert_output --regexp '^cavsim: --set: sumo_gate: .*$'
    assert_equal "${#lines[@]}" 1
    run "$CAVSIM" run scenarios/field.ini --set sumo_gate=-1 --out "$T/x"
    assert_failure 2
    assert_output --partial "sumo_gate"
    run "$CAVSIM" run scenarios/field.ini --set sumo_drivers=krauss --out "$T/x"
    assert_failure 2
    assert_output --regexp "^cavsim: .*sumo_drivers.*must be paper or field"
    assert_equal "${#lines[@]}" 1
    # a name is never a path: no file name gets through
    run "$CAVSIM" run scenarios/field.ini --set sumo_drivers=../../etc/x --out "$T/x"
    assert_failure 2
    assert_output --regexp "^cavsim: --set: sumo_drivers: "
    assert_equal "${#lines[@]}" 1
    [ ! -e "$T/x" ]
}

@test "a bad sumo_drivers in a file is refused naming the file, line and key" {
    sed 's/^sumo_drivers = field$/sumo_drivers = krauss/' scenarios/field.ini > "$T/bad.ini"
    line=$(grep -n '^sumo_drivers = krauss$' "$T/bad.ini" | cut -d: -f1)
    run "$CAVSIM" run "$T/bad.ini" --out "$T/x"
    assert_failure 2
    assert_output --partial "$T/bad.ini:$line: sumo_drivers"
    assert_equal "${#lines[@]}" 1
    sed 's/^sumo_gate = 0$/sumo_gate = 0.5/' scenarios/field.ini > "$T/bad2.ini"
    run "$CAVSIM" run "$T/bad2.ini" --out "$T/x"
    assert_failure 2
    assert_output --partial "sumo_gate"
}

@test "the paper's params.ini has no [sumo] section; the keys change nothing on the CTM" {
    "$CAVSIM" run scenarios/short.ini --case adaptive --seed 3 --out "$T/plain" >/dev/null
    run grep -c 'sumo_gate\|sumo_drivers\|^\[sumo\]' "$T/plain/params.ini"
    assert_output 0
    "$CAVSIM" run scenarios/short.ini --case adaptive --seed 3 --set sumo_gate=0 \
        --set sumo_drivers=field --out "$T/set" >/dev/null
    for f in density.csv estimate.csv cavs.csv waves.csv; do
        assert_same "$T/plain/$f" "$T/set/$f"
    done
    grep -q '^sumo_gate = 0$' "$T/set/params.ini"
}

@test "--keys lists both keys under [sumo] with their ranges" {
    run "$CAVSIM" run --keys
    assert_success
    assert_output --regexp '\[sumo\] +sumo_gate +1 +\[0, 1\]'
    assert_output --regexp '\[sumo\] +sumo_drivers +paper '
}
