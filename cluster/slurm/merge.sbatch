#!/bin/sh
# merge.sbatch - after every task of a sweep array (--dependency=afterok):
# merge OUTDIR/part1..M.csv into OUTDIR/all.csv, then check with
# `sweep --fill-in` that nothing is missing (it adds any job a part lacks,
# and refuses to start from nothing if the merge made no file).  Safe to
# resubmit: an all.csv already merged is not merged again.
#   sbatch --dependency=afterok:JOBID cluster/slurm/merge.sbatch SCENARIO OUTDIR M [sweep options]
# The sweep options must be those of the array (the sidecars must agree).
#SBATCH --job-name=cavsim-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=2:00:00
set -eu
[ $# -ge 3 ] || { echo "usage: merge.sbatch SCENARIO OUTDIR M [sweep options]" >&2; exit 2; }
scenario=$1 outdir=$2 m=$3
shift 3
cavsim=${CAVSIM:-${SLURM_SUBMIT_DIR:-.}/build/cavsim}
parts=""
k=1
while [ "$k" -le "$m" ]; do parts="$parts $outdir/part$k.csv"; k=$((k + 1)); done
# A merge writes all.csv whole or not at all (a temporary renamed), so an
# all.csv that exists is a finished merge: a resubmitted job (the fill-in
# killed or preempted) goes on to the fill-in.
if [ ! -e "$outdir/all.csv" ]; then
    # shellcheck disable=SC2086 # the part names have no blanks: OUTDIR is checked by submit.sh
    "$cavsim" merge "$outdir/all.csv" $parts
fi
exec "$cavsim" sweep "$scenario" --fill-in --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    --out "$outdir/all.csv" "$@"
