#!/bin/sh
# test_sumo_cli.sh - the command line around failures and summaries:
#  - a SUMO that dies in the middle of `cavsim run --plant sumo` (TraCI: the
#    sumo process is killed) gives exit 1 and one line naming SUMO, and the
#    rows written before stay, whole;
#  - bad scenarios of every kind exit 2 naming the file (and line) and key
#    (a scenario file that cannot be opened is an I/O failure: exit 1);
#  - summarize's median is the middle of the sorted delay ratios, and of the
#    sorted removable ratios that are defined (computed here with sort and
#    awk from the sweep's own rows);
#  - compare on both plants: compare.csv's removable_ratio is 1 for case none
#    and (tts - tts_free)/(tts_unc - tts_free) for full, from its own rows,
#    with one tts_free per plant.
cd "$(dirname "$0")/.." || exit 1
. tests/lib.sh sumo-cli

# ---- SUMO killed mid-run ----
"$CAVSIM" run scenarios/paper.ini --plant sumo --sumo-backend traci --case predefined \
    --out "$T/k" > "$T/k.out" 2> "$T/k.err" &
pid=$!
i=0
while [ $i -lt 600 ]; do # until 20 000 rows (400 steps) are on disk, 60 s at most
    n=0
    [ -f "$T/k/density.csv" ] && n=$(wc -l < "$T/k/density.csv")
    [ "$n" -gt 20000 ] && break
    sleep 0.1; i=$((i + 1))
done
sumo_pid=$(pgrep -P "$pid" sumo | head -n 1)
check "a sumo child runs under cavsim" [ -n "$sumo_pid" ]
[ -n "$sumo_pid" ] && kill -9 "$sumo_pid"
wait "$pid"; rc=$?
check "killed SUMO: exit 1" [ "$rc" -eq 1 ]
check "killed SUMO: one line on stderr" [ "$(wc -l < "$T/k.err")" -eq 1 ]
check "killed SUMO: the message names SUMO" grep -q "SUMO" "$T/k.err"
rows=$(wc -l < "$T/k/density.csv")
check "killed SUMO: rows written before stay ($rows lines)" [ "$rows" -gt 20000 ]
check "killed SUMO: whole rows, 3 fields each" \
    awk -F, 'NF != 3 { exit 1 }' "$T/k/density.csv"
check "killed SUMO: whole steps of 50 cells" [ $(((rows - 1) % 50)) -eq 0 ]
check "killed SUMO: the file ends with a newline" [ "$(tail -c 1 "$T/k/density.csv" | od -An -c | tr -d ' ')" = '\n' ]

# ---- bad scenarios: exit 2, file:line: key ----
expect2() { # expect2 NAME PATTERN FILE [ARGS]
    name=$1; pat=$2; shift 2
    "$CAVSIM" run "$@" --out "$T/x" > /dev/null 2> "$T/err"
    rc=$?
    if [ $rc -eq 2 ] && [ "$(wc -l < "$T/err")" -eq 1 ] && grep -q -- "$pat" "$T/err"; then
        ok "$name"
    else
        bad "$name (exit $rc: $(cat "$T/err"))"
    fi
}
printf '[fd]\nsigma = 40\nsigmaa = 3\n' > "$T/unknown.ini"
printf '[fd]\nsigma = forty\n' > "$T/nan.ini"
printf '[fd\nsigma = 40\n' > "$T/syntax.ini"
printf '[road]\nstep_s = 7.2\n' > "$T/cfl.ini"
printf '[cavs]\np_probe = 0.8\n' > "$T/sum.ini"
printf '[fd]\nalpha =\n' > "$T/empty.ini"
expect2 "unknown key" "unknown.ini:3: sigmaa: unknown key" "$T/unknown.ini"
expect2 "not a number" "nan.ini:2: sigma: not a number" "$T/nan.ini"
expect2 "syntax error" "syntax.ini:1" "$T/syntax.ini"
expect2 "CFL violated" "cfl.ini:2: step_s" "$T/cfl.ini"
expect2 "p_p + p_a > 1" "sum.ini:2: p_probe" "$T/sum.ini"
expect2 "missing value" "empty.ini:2: alpha" "$T/empty.ini"
"$CAVSIM" run "$T/nosuch.ini" --out "$T/x" > /dev/null 2> "$T/err"
rc=$?
check "missing scenario file: exit 1 (I/O), one line naming it" \
    sh -c "[ $rc -eq 1 ] && [ \$(wc -l < '$T/err') -eq 1 ] && grep -q 'nosuch.ini: cannot open' '$T/err'"
expect2 "--set out of range" "sigma: sigma (130)" scenarios/paper.ini --set sigma=130
expect2 "--set alpha outside [0,1]" "alpha" scenarios/paper.ini --set alpha=1.5

# ---- summarize: the median of the rows ----
"$CAVSIM" sweep scenarios/short.ini --runs 5 --set sweep.gap_km=0.5 --set sweep.p_probe=0.1 \
    --quiet --out "$T/m.csv" > /dev/null 2>&1
check "small sweep for the median" [ -s "$T/m.csv" ]
"$CAVSIM" summarize "$T/m.csv" --csv > "$T/m.sum"
for c in predefined adaptive all full; do
    want=$(awk -F, -v c=$c 'NR > 1 && $7 == c { print $10 }' "$T/m.csv" | sort -g | sed -n 3p)
    got=$(awk -F, -v c=$c 'NR > 1 && $5 == c { print $7 }' "$T/m.sum")
    check "median of $c = 3rd of 5 sorted ratios ($want)" \
        awk -v a="$want" -v b="$got" 'BEGIN { d = a - b; exit !(a != "" && d < 1e-6 && d > -1e-6) }'
    # removable_ratio ($12), empty ones left out: the middle one, or the mean of the two
    vals=$(awk -F, -v c=$c 'NR > 1 && $7 == c && $12 != "" { print $12 }' "$T/m.csv" | sort -g)
    n=$(echo "$vals" | grep -c .)
    want=$(echo "$vals" | awk '{ v[NR] = $1 }
        END { if (NR % 2) print v[(NR + 1) / 2]; else if (NR) print (v[NR / 2] + v[NR / 2 + 1]) / 2 }')
    got=$(awk -F, -v c=$c 'NR > 1 && $5 == c { print $11 }' "$T/m.sum")
    n_got=$(awk -F, -v c=$c 'NR > 1 && $5 == c { print $12 }' "$T/m.sum")
    check "median removable ratio of $c = middle of its $n defined ($want)" \
        awk -v a="$want" -v b="$got" 'BEGIN { d = a - b; exit !((a == "" && b == "") || (a != "" && b != "" && d < 1e-6 && d > -1e-6)) }'
    check "... removable_runs = $n" [ "$n_got" = "$n" ]
done

# ---- compare: both plants, removable ratio from compare.csv's own rows ----
"$CAVSIM" compare scenarios/sumo_fit.ini --seed 30 --case full --out "$T/cmp" > "$T/cmp.out" 2>&1
check "compare --case full exits 0" [ $? -eq 0 ]
check "compare.csv header" [ "$(head -1 "$T/cmp/compare.csv")" = \
    "plant,case,seed,tts_veh_h,tts_min_veh_h,delay_ratio,tts_free_veh_h,removable_ratio,messages,rmse,fuel_kg,co2_kg,fuel_ratio,co2_ratio" ]
check "compare.csv: none and full on both plants" [ "$(wc -l < "$T/cmp/compare.csv")" -eq 5 ]
check "compare.csv: fuel empty on the CTM, positive on SUMO with ratio 1 for none" \
    awk -F, 'NR > 1 && $1 == "ctm" && ($11 != "" || $13 != "") { exit 1 }
             NR > 1 && $1 == "sumo" && !($11 > 0 && $12 > $11) { exit 1 }
             NR > 1 && $1 == "sumo" && $2 == "none" && $13 != 1 { exit 1 }' "$T/cmp/compare.csv"
for plant in ctm sumo; do
    check "compare $plant: one tts_free for both cases, removable none = 1, full from its row" \
        awk -F, -v pl=$plant '
            $1 == pl && $2 == "none" { unc = $4; free = $7; rn = $8 }
            $1 == pl && $2 == "full" { tts = $4; free2 = $7; rf = $8 }
            END {
                if (free == "" || free != free2) exit 1
                if (unc - free < 1) exit !(rn == "" && rf == "")
                d = rf - (tts - free) / (unc - free)
                exit !(rn == 1 && rf != "" && d < 1e-8 && d > -1e-8)
            }' "$T/cmp/compare.csv"
done
check "compare: SUMO without waves is slower than TTS_min (dense micro traffic)" \
    awk -F, '$1 == "sumo" && $2 == "none" { exit !($7 > $5) }' "$T/cmp/compare.csv"

finish SUMO-CLI
