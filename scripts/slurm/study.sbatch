#!/bin/sh
# A planned ffmpc study on Slurm: one array task per shard, then the merge (docs/studies.md).
#
#   ffmpc study configs/study.toml --plan /shared/study
#   jobid=$(sbatch --parsable --array=0-9 scripts/slurm/study.sbatch /shared/study)
#   sbatch --dependency=afterok:$jobid scripts/slurm/study.sbatch --merge /shared/study
#
# Task I of an array of N runs `ffmpc study --shard I/N DIR` on the task's CPUs: every N-th run,
# each into its own folder of DIR/runs (a shard exits 0 when it recorded all its runs, failed
# ones included, so that the merge runs and lists them). `--merge DIR` writes DIR/study.json and
# DIR/tables.md. FFMPC names the ffmpc to run (default: the one on PATH); DIR must be an absolute
# path on a file system every node sees.
#SBATCH --job-name=ffmpc-study
#SBATCH --cpus-per-task=2
#SBATCH --output=ffmpc-study-%A_%a.out
set -eu

ffmpc=${FFMPC:-ffmpc}
if [ "${1:-}" = --merge ]; then
  [ $# -eq 2 ] || { echo "study.sbatch: usage: study.sbatch --merge DIR" >&2; exit 2; }
  exec "$ffmpc" study --merge "$2"
fi
[ $# -eq 1 ] || { echo "study.sbatch: usage: study.sbatch DIR (as an array job)" >&2; exit 2; }
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ] || [ -z "${SLURM_ARRAY_TASK_COUNT:-}" ]; then
  echo "study.sbatch: not an array task: submit it with sbatch --array=0-<N-1>" >&2
  exit 2
fi
# The array's indices must be 0..N-1: each index is one shard.
if [ "${SLURM_ARRAY_TASK_MIN:-0}" -ne 0 ] ||
  [ "${SLURM_ARRAY_TASK_MAX:-0}" -ne $((SLURM_ARRAY_TASK_COUNT - 1)) ]; then
  echo "study.sbatch: the array must be --array=0-$((SLURM_ARRAY_TASK_COUNT - 1))" >&2
  exit 2
fi
exec "$ffmpc" study --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" "$1" \
  --threads "${SLURM_CPUS_PER_TASK:-1}"
