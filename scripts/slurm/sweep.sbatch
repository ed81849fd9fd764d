#!/usr/bin/env bash
# A sweep split over a Slurm job array: task I of N runs partition I/N into its own directory
# on shared storage; when all are done, merge them:
#   sbatch --array=0-7 scripts/slurm/sweep.sbatch my-sweep.toml /shared/runs/my-sweep
#   foresight manifest merge /shared/runs/my-sweep/part-* --out /shared/runs/my-sweep/merged
# A preempted or failed task is rerun with the same index and picks up where it stopped.
#SBATCH --job-name=foresight-sweep
#SBATCH --cpus-per-task=8
#SBATCH --mem=16G
#SBATCH --time=04:00:00
#SBATCH --requeue
set -euo pipefail
CONFIG=${1:?usage: sbatch --array=0-(N-1) sweep.sbatch SWEEP.toml OUT_ROOT}
ROOT=${2:?usage: sbatch --array=0-(N-1) sweep.sbatch SWEEP.toml OUT_ROOT}
BIN=${FORESIGHT_BIN:-foresight}
I=${SLURM_ARRAY_TASK_ID:?run as a job array}
N=${SLURM_ARRAY_TASK_COUNT:?run as a job array}
OUT="$ROOT/part-$I"
resume=()
[ -f "$OUT/manifest.json" ] && resume=(--resume)
exec "$BIN" sweep --config "$CONFIG" --out "$OUT" --partition "$I/$N" \
  --workers "${SLURM_CPUS_PER_TASK:-1}" "${resume[@]}"
