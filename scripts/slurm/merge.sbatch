#!/usr/bin/env bash
# After every run and planner task of a study (scripts/slurm/submit.sh makes it
# depend on both arrays, afterany): summarises and draws the merged run folders
# under $AIRIS_OUT, and with $AIRIS_EXPORT set exports them as committed results,
# only if the study is complete (`--plot-only --complete`). Otherwise it fails,
# quoting the last lines of each task that failed ($AIRIS_RUN_JOB,
# $AIRIS_PLANNERS_JOB), so the cause shows in this job's own output.
#SBATCH --job-name=airis-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=4G
#SBATCH --time=01:00:00
#SBATCH --output=slurm-%x-%j.out
set -euo pipefail
study="${1:?usage: merge.sbatch STUDY [study flags...]}"
shift
: "${AIRIS_OUT:=runs}"
bin="${AIRIS_BIN:-target/release/examples/$study}"
export_flag=()
[ -n "${AIRIS_EXPORT:-}" ] && export_flag=(--export "$AIRIS_EXPORT")
failed=0
for job in ${AIRIS_RUN_JOB:-} ${AIRIS_PLANNERS_JOB:-}; do
    # Each array task's record: its index and exit code (kept by slurmctld for a while).
    while read -r task code; do
        [ "$code" = "0:0" ] && continue
        failed=1
        name=$(scontrol show job -o "${job}_${task}" 2>/dev/null | grep -o 'JobName=[^ ]*' | cut -d= -f2 || true)
        echo "merge: task ${job}_${task} exited with ${code}; its last lines:" >&2
        tail -n 5 "slurm-${name:-airis-run}-${job}_${task}.out" >&2 2>/dev/null || true
    done < <(scontrol show job -o "$job" 2>/dev/null | sed -n 's/.*ArrayTaskId=\([0-9]*\).*ExitCode=\([0-9:]*\).*/\1 \2/p')
done
if ! "$bin" --plot-only --complete --out "$AIRIS_OUT" ${export_flag[@]+"${export_flag[@]}"} "$@"; then
    echo "merge: the study is not complete; it was not summarised" >&2
    exit 1
fi
[ "$failed" = 0 ] || { echo "merge: some tasks failed (above), though the study is complete" >&2; exit 1; }
