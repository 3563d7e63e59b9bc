#!/usr/bin/env bash
# One run of a study's manifest per array task (scripts/slurm/submit.sh submits it):
# the run of index $SLURM_ARRAY_TASK_ID into the shared $AIRIS_OUT. A task that is
# cancelled and requeued (`scontrol requeue`, preemption) resumes its run from its
# last checkpoint, exactly: the finished logs are byte-identical to an uninterrupted
# run's. A finished run is skipped.
#SBATCH --job-name=airis-run
#SBATCH --cpus-per-task=1
#SBATCH --mem=4G
#SBATCH --time=24:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail
study="${1:?usage: run.sbatch STUDY [study flags...]}"
shift
: "${AIRIS_OUT:=runs}"
bin="${AIRIS_BIN:-target/release/examples/$study}"
[ -x "$bin" ] || { echo "build first: cargo build --release --examples ($bin missing)" >&2; exit 2; }
exec "$bin" --run "${SLURM_ARRAY_TASK_ID:?an array task}" --jobs 1 --quiet --out "$AIRIS_OUT" "$@"
