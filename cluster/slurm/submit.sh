#!/bin/sh
# submit.sh - submit a cavsim sweep to Slurm from a login node: an array of
# M tasks (cluster/slurm/sweep.sbatch, shard K/M each) and the merge as a
# job that starts when all of them succeeded (cluster/slurm/merge.sbatch,
# --dependency=afterok).  Works from any directory: paths are made absolute,
# and the jobs run in the repository root (so defaults such as
# build/sumo/freeway.net.xml resolve).
#
#   cluster/slurm/submit.sh SCENARIO OUTDIR M [cavsim sweep options...]
#   e.g. cluster/slurm/submit.sh scenarios/sumo_fit.ini out/sumo 16 --plant sumo
#
# Result: OUTDIR/all.csv (and .meta); logs in OUTDIR/logs/.  Prints the two
# job ids.  Environment: CAVSIM (default: the repository's build/cavsim),
# SBATCH_ARGS (extra sbatch options for both jobs, e.g. "--partition=long").
set -eu
[ $# -ge 3 ] || { sed -n '2,16p' "$0" >&2; exit 2; }
root=$(cd "$(dirname "$0")/../.." && pwd)
abs() { case $1 in /*) echo "$1" ;; *) echo "$(pwd)/$1" ;; esac; }
scenario=$(abs "$1")
outdir=$(abs "$2")
m=$3
shift 3
case $m in '' | *[!0-9]*) echo "submit.sh: M must be a positive number, got '$m'" >&2; exit 2 ;; esac
[ "$m" -ge 1 ] || { echo "submit.sh: M must be at least 1" >&2; exit 2; }
[ -f "$scenario" ] || { echo "submit.sh: $scenario: no such scenario file" >&2; exit 2; }
case $outdir in *[[:space:]]*) echo "submit.sh: OUTDIR must not contain blanks" >&2; exit 2 ;; esac
CAVSIM=$(abs "${CAVSIM:-$root/build/cavsim}")
[ -x "$CAVSIM" ] || { echo "submit.sh: $CAVSIM: not built (run make)" >&2; exit 2; }
export CAVSIM
mkdir -p "$outdir/logs"
# shellcheck disable=SC2086 # SBATCH_ARGS is a list of options
array=$(sbatch --parsable ${SBATCH_ARGS:-} --array="1-$m" --chdir="$root" \
    --output="$outdir/logs/sweep_%a.log" --export=ALL \
    "$root/cluster/slurm/sweep.sbatch" "$scenario" "$outdir" "$m" "$@")
array=${array%%;*}
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_ARGS:-} --dependency="afterok:$array" --chdir="$root" \
    --output="$outdir/logs/merge.log" --export=ALL \
    "$root/cluster/slurm/merge.sbatch" "$scenario" "$outdir" "$m" "$@")
merge=${merge%%;*}
echo "sweep array $array (tasks 1-$m), merge $merge -> $outdir/all.csv"
