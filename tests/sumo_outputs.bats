#!/usr/bin/env bats
# SUMO's own outputs per run, fuel and CO2, and networks for any road length.
# scenarios/short.ini has a 2 km road, so every SUMO run here also runs on a
# network built for a length other than the 5 km of sumo_net/.
load helper

# Vehicles on main per plant step, from SUMO's fcd.xml (time - one SUMO
# step, as "t count" lines) and from a run's density.csv (cells x 0.1 km).
fcd_counts() {
    "$PYTHON" - "$1" <<'PY'
import sys, xml.etree.ElementTree as ET
for ts in ET.parse(sys.argv[1]).getroot().iter("timestep"):
    n = sum(1 for v in ts.iter("vehicle") if v.get("lane", "").startswith("main_"))
    print("%g %d" % (round(float(ts.get("time")) - 0.6, 6), n))
PY
}
density_counts() {
    awk -F, 'NR > 1 { n[$1] += $3 * 0.1 } END { for (t in n) printf "%g %d\n", t, n[t] + 0.5 }' "$1" | sort -g
}
# Sum of an attribute of edge `main` over all intervals of a meandata file.
edge_sum() {
    "$PYTHON" - "$1" "$2" <<'PY'
import sys, xml.etree.ElementTree as ET
print(sum(float(e.get(sys.argv[2])) for e in ET.parse(sys.argv[1]).getroot().iter("edge")
          if e.get("id") == "main"))
PY
}
col() { # col FILE NAME: the value of column NAME in the one row of FILE
    awk -F, -v c="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == c) k = i } NR == 2 { print $k }' "$1"
}

@test "run --sumo-output: every run's own files in DIR/sumo/<case>/, none/ and nowaves/" {
    run "$CAVSIM" run scenarios/short.ini --plant sumo --case full \
        --sumo-output fcd,tripinfo,edgedata,summary --out "$T/r"
    assert_success
    for c in full none nowaves; do
        for f in fcd.xml tripinfo.xml edgedata.xml edgedata_emissions.xml summary.xml; do
            [ -s "$T/r/sumo/$c/$f" ] || fail "missing $c/$f"
        done
    done
    # the files of case full are that run's: tripinfo (unfinished trips
    # included) lists every vehicle it had, the ones on the road at t = 0
    # (density.csv) and the ones that entered (summary.csv); fcd has a
    # snapshot per plant step (0.2 h / 3.6 s), the first the road of t = 0
    fcd_counts "$T/r/sumo/full/fcd.xml" > "$T/fcd"
    density_counts "$T/r/density.csv" > "$T/dens"
    assert_equal "$(wc -l < "$T/fcd")" 200
    assert_equal "$(head -1 "$T/fcd")" "$(head -1 "$T/dens")"
    n0=$(head -1 "$T/dens" | cut -d' ' -f2)
    assert_equal "$(grep -c '<tripinfo ' "$T/r/sumo/full/tripinfo.xml")" \
        "$((n0 + $(col "$T/r/summary.csv" veh_in)))"
    # ... and the reference runs wrote their own, not over it
    run cmp -s "$T/r/sumo/full/fcd.xml" "$T/r/sumo/none/fcd.xml"
    assert_failure
    run cmp -s "$T/r/sumo/none/fcd.xml" "$T/r/sumo/nowaves/fcd.xml"
    assert_failure
    run cmp -s "$T/r/sumo/full/tripinfo.xml" "$T/r/sumo/none/tripinfo.xml"
    assert_failure
    # with the trips' fuel and emissions
    grep -q '<emissions .*fuel_abs=' "$T/r/sumo/full/tripinfo.xml"
}

@test "fuel and CO2: positive, burnt like petrol, SUMO's own edge totals agree" {
    "$CAVSIM" run scenarios/short.ini --plant sumo --case adaptive --sumo-output edgedata \
        --out "$T/f" > /dev/null
    fuel=$(col "$T/f/summary.csv" fuel_kg)
    co2=$(col "$T/f/summary.csv" co2_kg)
    ratio=$(col "$T/f/summary.csv" fuel_ratio)
    # SUMO's meandata integrates the same emission model per step by itself
    sumo_fuel=$(edge_sum "$T/f/sumo/adaptive/edgedata_emissions.xml" fuel_abs)
    sumo_co2=$(edge_sum "$T/f/sumo/adaptive/edgedata_emissions.xml" CO2_abs)
    echo "# fuel $fuel kg (SUMO's edgedata $sumo_fuel mg), CO2 $co2 kg, fuel ratio $ratio" >&3
    awk -v f="$fuel" -v c="$co2" -v sf="$sumo_fuel" -v sc="$sumo_co2" 'BEGIN {
        ok = f > 0 && c / f > 3.0 && c / f < 3.3 &&
             (f * 1e6 - sf) / sf < 0.02 && (sf - f * 1e6) / sf < 0.02 &&
             (c * 1e6 - sc) / sc < 0.02 && (sc - c * 1e6) / sc < 0.02
        exit !ok }'
    # the ratio is against the none run of the same draw: its fuel is fuel / ratio,
    # which SUMO's own totals of that run confirm
    none_fuel=$(edge_sum "$T/f/sumo/none/edgedata_emissions.xml" fuel_abs)
    awk -v f="$fuel" -v r="$ratio" -v sf="$none_fuel" 'BEGIN {
        u = f / r * 1e6; exit !((u - sf) / sf < 0.02 && (sf - u) / sf < 0.02) }'
    # the CTM has no emission model: the columns are empty
    "$CAVSIM" run scenarios/short.ini --case adaptive --out "$T/c" > /dev/null
    assert_equal "$(col "$T/c/summary.csv" fuel_kg)" ""
    assert_equal "$(col "$T/c/summary.csv" fuel_ratio)" ""
}

@test "the SUMO network follows road_km: a 3 km road is built, cached and run" {
    own_sumo_dir # its build/sumo/ has no 3 km network yet
    run "$CAVSIM" run scenarios/short.ini --plant sumo --set road_km=3 --out "$T/n"
    assert_success
    grep -q '<lane id="main_0" index="0" speed="27.78" length="3000.00"' build/sumo/freeway_3000m.net.xml
    [ "$(col "$T/n/summary.csv" veh_in)" -gt 0 ]
    assert_equal "$(awk -F, 'NR > 1 { print $2 }' "$T/n/density.csv" | sort -n | tail -1)" 29
    # a network given with --sumo-net must still fit
    run "$CAVSIM" run scenarios/short.ini --plant sumo --sumo-net build/sumo/freeway_3000m.net.xml \
        --out "$T/x"
    assert_failure 2
    assert_output --partial "road_km"
}

@test "sweep --sumo-output: one directory per job and case, summarize's fuel medians" {
    run "$CAVSIM" sweep scenarios/short.ini --plant sumo --runs 2 --set sweep.gap_km=0.5 \
        --set sweep.p_probe=0.1 --set sweep.cases=none,full --sumo-output tripinfo --jobs 2 \
        --quiet --out "$T/s.csv"
    assert_success
    for r in 0 1; do
        for c in none full nowaves; do
            [ -s "$T/s.sumo/G0.5_pp0.1_pa0.3_run$r/$c/tripinfo.xml" ] || fail "run $r $c"
        done
    done
    run cmp -s "$T/s.sumo/G0.5_pp0.1_pa0.3_run0/full/tripinfo.xml" \
        "$T/s.sumo/G0.5_pp0.1_pa0.3_run1/full/tripinfo.xml"
    assert_failure
    # fuel_ratio of none is 1; summarize's median of two is their mean
    awk -F, 'NR > 1 && $7 == "none" && $20 != 1 { exit 1 }' "$T/s.csv"
    want=$(awk -F, 'NR > 1 && $7 == "full" { s += $20; n++ } END { printf "%.9f", s / n }' "$T/s.csv")
    "$CAVSIM" summarize --csv "$T/s.csv" > "$T/sum.csv"
    got=$(awk -F, '$5 == "full" { print $13 }' "$T/sum.csv")
    awk -v a="$want" -v b="$got" 'BEGIN { d = a - b; exit !(b != "" && d < 1e-5 && d > -1e-5) }'  # 6 digits
    run "$CAVSIM" summarize "$T/s.csv"
    assert_output --partial "median fuel ratio / CO2 ratio"
}

@test "resuming a sweep file without the fuel columns is refused as an older format" {
    "$CAVSIM" sweep scenarios/short.ini --runs 1 --set sweep.gap_km=0.5 --set sweep.p_probe=0.1 \
        --quiet --out "$T/o.csv"
    cut -d, -f1-17,22- "$T/o.csv" > "$T/v2.csv"
    cp "$T/o.csv.meta" "$T/v2.csv.meta"
    run "$CAVSIM" sweep scenarios/short.ini --runs 1 --set sweep.gap_km=0.5 --set sweep.p_probe=0.1 \
        --quiet --out "$T/v2.csv"
    assert_failure 2
    assert_output --partial "older format"
    run "$CAVSIM" summarize "$T/v2.csv"
    assert_success
}
