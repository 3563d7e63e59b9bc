#!/usr/bin/env bash
# One shard of an airis study per array task. Submit with scripts/slurm/submit.sh,
# or by hand:
#   sbatch --array=0-15 scripts/slurm/study.sbatch ablation --full --seeds 3
# Each task runs the runs whose index is i mod k (k = the array's size) into the
# shared $AIRIS_OUT folder; a task that is requeued resumes its runs from their
# checkpoints, and finished runs are skipped.
#SBATCH --job-name=airis-study
#SBATCH --cpus-per-task=1
#SBATCH --mem=4G
#SBATCH --time=24:00:00
#SBATCH --requeue
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail
study="${1:?usage: study.sbatch STUDY [study flags...]}"
shift
: "${AIRIS_OUT:=runs}"
: "${SLURM_ARRAY_TASK_ID:=0}"
count="${SLURM_ARRAY_TASK_COUNT:-1}"
bin="${AIRIS_BIN:-target/release/examples/$study}"
[ -x "$bin" ] || { echo "build first: cargo build --release --examples ($bin missing)" >&2; exit 2; }
exec "$bin" --shard "$SLURM_ARRAY_TASK_ID/$count" --jobs 1 --quiet --out "$AIRIS_OUT" "$@"
