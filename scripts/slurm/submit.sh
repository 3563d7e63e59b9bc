#!/usr/bin/env bash
# Submits a study to Slurm as one array task per run, one per scenario's planners,
# and a dependent merge job that summarises, draws and (with AIRIS_EXPORT) exports:
#   scripts/slurm/submit.sh STUDY [study flags...]
#   scripts/slurm/submit.sh ablation --full --seeds 10
# The tasks come from the study's manifest (`STUDY --manifest [flags]`), so Slurm
# balances the load: a long run holds one task, not a static share of the runs.
# Environment: AIRIS_OUT (the shared run folder, default runs), AIRIS_EXPORT (export
# the finished study there, e.g. results), AIRIS_BIN (the study binary, default
# target/release/examples/STUDY, built here when AIRIS_BIN is unset),
# AIRIS_SBATCH (extra sbatch flags for every job: partition, account, time, memory).
# Prints the three job ids. The merge job (afterany) fails, quoting each failed task's
# error, unless every run finished and every planner flew: a partial study is never
# summarised as complete.
set -euo pipefail
# The jobs run (and write their slurm-*.out logs) in the folder this is called from.
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
study="${1:?usage: submit.sh STUDY [study flags...]}"
shift
if [ -z "${AIRIS_BIN:-}" ]; then
    (cd "$root" && cargo build --release --example "$study" >&2)
fi
bin="${AIRIS_BIN:-$root/target/release/examples/$study}"
: "${AIRIS_OUT:=runs}"
read -r -a extra <<< "${AIRIS_SBATCH:-}"
manifest=$("$bin" --manifest --out "$AIRIS_OUT" "$@")
runs=$(printf '%s\n' "$manifest" | grep -c '^run' || true)
planners=$(printf '%s\n' "$manifest" | grep -c '^planners' || true)
[ "$runs" -gt 0 ] || { echo "submit.sh: $study's manifest has no runs" >&2; exit 2; }
export AIRIS_OUT AIRIS_BIN="$bin"
run_job=$(sbatch --parsable ${extra[@]+"${extra[@]}"} --array="0-$((runs - 1))" "$here/run.sbatch" "$study" "$@")
plan_job=$(sbatch --parsable ${extra[@]+"${extra[@]}"} --array="0-$((planners - 1))" "$here/planners.sbatch" "$study" "$@")
merge_job=$(AIRIS_RUN_JOB=$run_job AIRIS_PLANNERS_JOB=$plan_job sbatch --parsable ${extra[@]+"${extra[@]}"} \
    --dependency="afterany:${run_job}:${plan_job}" "$here/merge.sbatch" "$study" "$@")
echo "runs: job $run_job ($runs tasks); planners: job $plan_job ($planners tasks); merge: job $merge_job"
