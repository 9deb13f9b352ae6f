#!/bin/sh
# bench_cli.sh - the whole paper sweep (scenarios/paper.ini: 4 G x 4 p_p x
# 100 runs x 5 cases = 8000 one-hour runs) on every CPU, timed from outside.
# Prints the wall time, runs per second, and time per one-hour run (wall
# time per run on all CPUs, and the mean wall_s a worker spent on one run).
# Each job also runs its draw without waves, which has no row of its own:
# the rates count rows, 5 of every 6 runs made.
cd "$(dirname "$0")/.." || exit 1
CAVSIM=${CAVSIM:-build/cavsim}
N=$(nproc)
T=$(mktemp -d "${TMPDIR:-/tmp}/cavsim-bench.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT
t0=$(date +%s.%N)
"$CAVSIM" sweep scenarios/paper.ini --jobs "$N" --quiet --out "$T/paper.csv" || exit 1
t1=$(date +%s.%N)
runs=$(($(wc -l < "$T/paper.csv") - 1))
awk -v t0="$t0" -v t1="$t1" -v n="$runs" -v cpus="$N" -v f="$T/paper.csv" 'BEGIN {
    s = t1 - t0
    while ((getline line < f) > 0)
        if (k++ > 0) { nf = split(line, a, ","); w += a[nf] } # wall_s, the last column
    printf "bench_cli: paper sweep, %d one-hour runs on %d CPUs: %.2f s\n", n, cpus, s
    printf "bench_cli:   %.0f runs/s; %.3f ms wall per run on all CPUs, %.3f ms per run in a worker\n",
           n / s, 1000 * s / n, 1000 * w / n
}'
