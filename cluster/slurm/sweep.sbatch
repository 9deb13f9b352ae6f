#!/bin/sh
# sweep.sbatch - one task of a cavsim sweep array: shard K/M of the sweep,
# K = $SLURM_ARRAY_TASK_ID, into OUTDIR/partK.csv (resumable: a requeued or
# resubmitted task adds only what its part lacks).  Submit through
# cluster/slurm/submit.sh, which sets --array=1-M, the working directory and
# $CAVSIM; by hand:
#   sbatch --array=1-M cluster/slurm/sweep.sbatch SCENARIO OUTDIR M [sweep options]
# Resources: one core per task; a SUMO run (libsumo, the 5 km network) needs
# well under 1 GB; a task of the full SUMO grid in 8 slices runs about 1000
# jobs of ~6 SUMO hours each, ~4 s per SUMO hour: raise --time for fewer slices.
#SBATCH --job-name=cavsim-sweep
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=12:00:00
set -eu
[ $# -ge 3 ] || { echo "usage: sweep.sbatch SCENARIO OUTDIR M [sweep options]" >&2; exit 2; }
scenario=$1 outdir=$2 m=$3
shift 3
k=${SLURM_ARRAY_TASK_ID:?sweep.sbatch runs as an array job (--array=1-M)}
cavsim=${CAVSIM:-${SLURM_SUBMIT_DIR:-.}/build/cavsim}
exec "$cavsim" sweep "$scenario" --shard "$k/$m" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    --out "$outdir/part$k.csv" "$@"
