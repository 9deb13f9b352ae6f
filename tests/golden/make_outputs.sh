#!/bin/sh
# tests/golden/make_outputs.sh CAVSIM DIR [quick]
#
# Writes a fixed set of cavsim outputs into DIR (which must not exist), so that
# two builds can be compared output by output (tests/golden/compare_outputs.py):
# the paper's method on the CTM (every case, two draws, both observers, the
# sensing channel), every controller the CTM runs and a variant, both corridors,
# a small sweep of cases and one of controllers with their summaries, and on
# SUMO (libsumo) a run of the paper's law, FollowerStopper, a corridor, vsl's
# signs and `compare`.  'quick' leaves SUMO out (about 5 s instead of ~3 min).
# Run it from the top of the checkout whose scenarios it should read.
set -eu
C=$1; D=$2; quick=${3:-}
[ ! -e "$D" ] || { echo "make_outputs.sh: $D exists" >&2; exit 2; }
mkdir -p "$D"
run() { out=$1; shift; "$C" run "$@" --out "$D/$out" 2>> "$D/stderr.txt"; }
for seed in 1 30; do
    for c in none predefined adaptive all full detectors; do
        run "paper_s${seed}_$c" scenarios/paper.ini --seed $seed --case $c
    done
done
run enkf scenarios/paper.ini --seed 30 --case adaptive --observer enkf
run channel scenarios/paper.ini --seed 30 --case adaptive --set noise=0.3 --set p_loss=0.2 --set latency_steps=2
for ctl in jad vsl; do run "ctm_$ctl" scenarios/paper.ini --seed 30 --case adaptive --set controller=$ctl; done
run ctm_variant scenarios/paper.ini --seed 30 --case full --set reserve_below=2 --G 1.5
run fit_ctm scenarios/sumo_fit.ini --seed 30 --case adaptive
for s in lanedrop onramp; do run "corr_$s" scenarios/corridor_$s.ini --seed 7 --case adaptive; done
"$C" sweep scenarios/paper.ini --runs 3 --jobs 2 --set sweep.gap_km=0.5,1.5 --set sweep.p_probe=0.1 \
    --out "$D/sweep_cases.csv" 2>> "$D/stderr.txt"
"$C" sweep scenarios/paper.ini --runs 3 --jobs 2 --set sweep.gap_km=1.5 --set sweep.p_probe=0.1 \
    --set sweep.controller=paper,jad,vsl,paper+reserve_below=2 --out "$D/sweep_ctl.csv" 2>> "$D/stderr.txt"
for f in sweep_cases sweep_ctl; do
    "$C" summarize "$D/$f.csv" > "$D/$f.summary.txt"
    "$C" summarize "$D/$f.csv" --csv > "$D/$f.summary.csv"
done
[ "$quick" = quick ] && exit 0
run sumo_paper scenarios/sumo_fit.ini --plant sumo --seed 30 --case adaptive
run sumo_fs scenarios/sumo_fit.ini --plant sumo --seed 30 --case full --set controller=followerstopper
run sumo_vsl scenarios/sumo_fit.ini --plant sumo --seed 30 --case full --set controller=vsl
run sumo_lanedrop scenarios/corridor_lanedrop.ini --plant sumo --seed 7 --case adaptive
"$C" compare scenarios/sumo_fit.ini --seed 30 --out "$D/compare" 2>> "$D/stderr.txt"
