#!/usr/bin/env bash
# One run of a study's manifest per array task (scripts/slurm/submit.sh submits it):
# the run of index $SLURM_ARRAY_TASK_ID into the shared $AIRIS_OUT. A task that is
# cancelled and requeued (`scontrol requeue`, preemption) resumes its run from its
# last checkpoint, exactly: the finished logs are byte-identical to an uninterrupted
# run's. A finished run is skipped.
# Two minutes before the time limit Slurm sends SIGUSR1 (`--signal=B:USR1@120`; also
# `scancel --signal=USR1 --batch`): this script passes it on, the run writes its
# checkpoint and exits 75, and the task requeues itself, losing nothing.
#SBATCH --job-name=airis-run
#SBATCH --cpus-per-task=1
#SBATCH --mem=4G
#SBATCH --time=24:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=slurm-%x-%A_%a.out
#SBATCH --signal=B:USR1@120
set -euo pipefail
study="${1:?usage: run.sbatch STUDY [study flags...]}"
shift
: "${AIRIS_OUT:=runs}"
bin="${AIRIS_BIN:-target/release/examples/$study}"
[ -x "$bin" ] || { echo "build first: cargo build --release --examples ($bin missing)" >&2; exit 2; }
"$bin" --run "${SLURM_ARRAY_TASK_ID:?an array task}" --jobs 1 --quiet --out "$AIRIS_OUT" "$@" &
pid=$!
trap 'kill -USR1 "$pid" 2>/dev/null || true' USR1 TERM
# A trapped signal interrupts `wait`: wait again until the run itself has exited.
while :; do
    wait "$pid" && code=0 || code=$?
    kill -0 "$pid" 2>/dev/null || break
done
if [ "$code" = 75 ]; then
    echo "run.sbatch: the run checkpointed on a signal; requeueing ${SLURM_JOB_ID:-}" >&2
    scontrol requeue "${SLURM_JOB_ID:?}"
    exit 0
fi
exit "$code"
