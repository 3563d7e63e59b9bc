#!/usr/bin/env bash
# The reference planners of one scenario of a study's manifest per array task
# (scripts/slurm/submit.sh submits it); a planner file whose identity matches is kept.
#SBATCH --job-name=airis-planners
#SBATCH --cpus-per-task=1
#SBATCH --mem=4G
#SBATCH --time=24:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail
study="${1:?usage: planners.sbatch STUDY [study flags...]}"
shift
: "${AIRIS_OUT:=runs}"
bin="${AIRIS_BIN:-target/release/examples/$study}"
[ -x "$bin" ] || { echo "build first: cargo build --release --examples ($bin missing)" >&2; exit 2; }
exec "$bin" --planners "${SLURM_ARRAY_TASK_ID:?an array task}" --jobs 1 --quiet --out "$AIRIS_OUT" "$@"
