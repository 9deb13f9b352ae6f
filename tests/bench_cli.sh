#!/bin/sh
# bench_cli.sh - the sweeps as users run them, timed from outside:
#   - the paper's CTM sweep (scenarios/paper.ini; BENCH_FULL=1: all 100
#     draws, else 20), on 1 worker and on every CPU: wall and CPU seconds,
#     runs per second, CPU ms per one-hour run;
#   - a SUMO sweep (scenarios/sumo_fit.ini, libsumo, one grid point, 4 draws
#     of 0.1 h; BENCH_FULL=1: 4 draws of the whole hour) on 1 and 2 workers:
#     the speed-up.
# A row is one closed-loop one-hour run's result; a job also runs its draw
# without waves (no row of its own), and on the CTM a worker runs case none
# and the draw without waves once per seed for the whole grid (sweep.c,
# reuse): the rates count rows, the runs actually made are said beside.
cd "$(dirname "$0")/.." || exit 1
CAVSIM=${CAVSIM:-build/cavsim}
N=$(nproc)
T=$(mktemp -d "${TMPDIR:-/tmp}/cavsim-bench.XXXXXX") || exit 1
trap 'rm -rf "$T"' EXIT

# timed CMD...: run CMD; sets $wall and $cpu (seconds; the CPU of the
# shell's children from times, before and after, read in this shell)
timed() {
    times > "$T/times0"
    t0=$(date +%s.%N)
    "$@" || return 1
    t1=$(date +%s.%N)
    times > "$T/times1"
    wall=$(echo "$t0 $t1" | awk '{ printf "%.3f", $2 - $1 }')
    cpu=$(awk 'FNR == 2 { split($1, u, "m"); split($2, s, "m"); sub("s", "", u[2]); sub("s", "", s[2])
                         c = u[1] * 60 + u[2] + s[1] * 60 + s[2]; t += (FILENAME ~ /times1$/) ? c : -c }
               END { printf "%.3f", t }' "$T/times0" "$T/times1")
}

if [ "${BENCH_FULL:-0}" = 1 ]; then RUNS=100; SUMO_H=1; else RUNS=20; SUMO_H=0.1; fi
for jobs in 1 "$N"; do
    rm -f "$T/paper.csv" "$T/paper.csv.meta"
    timed "$CAVSIM" sweep scenarios/paper.ini --runs "$RUNS" --jobs "$jobs" --quiet \
        --out "$T/paper.csv" || exit 1
    rows=$(($(wc -l < "$T/paper.csv") - 1))
    # runs made: the rows that took time, plus one run without waves per case none run
    made=$(awk -F, 'NR > 1 && $22 > 0 { n++; if ($7 == "none") n++ } END { print n + 0 }' "$T/paper.csv")
    echo "$wall $cpu" | awk -v rows="$rows" -v made="$made" -v jobs="$jobs" '{
        printf "bench_cli: paper sweep, %d draws/point, %d rows (%d one-hour runs made), %d worker(s): %.2f s wall, %.2f s CPU, %.0f rows/s, %.3f ms CPU per row\n",
               rows / 80, rows, made, jobs, $1, $2, rows / $1, 1000 * $2 / rows }'
done

sumo_wall=""
for jobs in 1 2; do
    rm -f "$T/sumo.csv" "$T/sumo.csv.meta"
    timed "$CAVSIM" sweep scenarios/sumo_fit.ini --plant sumo --runs 4 --jobs "$jobs" --quiet \
        --set sweep.gap_km=0.5 --set sweep.p_probe=0.1 --set duration_h="$SUMO_H" \
        --set wave_start_max_h="$(echo "$SUMO_H" | awk '{ print $1 / 2 }')" \
        --out "$T/sumo.csv" || exit 1
    echo "bench_cli: SUMO sweep, 4 jobs of 6 runs of $SUMO_H h (libsumo), $jobs worker(s): $wall s wall, $cpu s CPU"
    sumo_wall="$sumo_wall $wall"
done
echo "$sumo_wall" | awk '{ printf "bench_cli: SUMO sweep speed-up on 2 workers: %.2fx\n", $1 / $2 }'
