#!/usr/bin/env bash
# The Slurm test on the local one-node cluster (scripts/slurm/local-cluster.sh):
# submits a small study (the ablation: 8 variants x 2 seeds, 40 episodes, the
# planners on 2 held-out episodes) with submit.sh, requeues one run task mid-run
# (after its first checkpoint) and sends another SIGUSR1 (the run checkpoints, exits
# 75 and requeues itself), waits for the merge job, then runs the same study
# with the study example alone and compares every run's episodes.csv, eval.csv and
# trajectory.csv, the planners' files, and summary.md (less its wall-time column)
# byte for byte (updates.csv holds wall times), and prints what sacct recorded for
# every task (state, elapsed time, MaxRSS). Exits non-zero, saying why, on any difference,
# a failed job, or a cluster that does not start.
#   scripts/slurm/test-local.sh            # builds the ablation example first
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
work=${AIRIS_SLURM_TEST_DIR:-/tmp/airis-slurm-test}
flags=(--episodes 40 --seeds 2 --eval-episodes 2 --eval-every 20 --checkpoint-every 1)
t0=$SECONDS
"$here/local-cluster.sh" start
export SLURM_CONF=${AIRIS_SLURM_DIR:-/tmp/airis-slurm}/slurm.conf
(cd "$root" && cargo build --release --example ablation >&2)
bin="$root/target/release/examples/ablation"
rm -rf "$work" && mkdir -p "$work" && cd "$work"
out=$(AIRIS_BIN="$bin" AIRIS_OUT="$work/slurm" "$here/submit.sh" ablation "${flags[@]}")
echo "$out"
run_job=$(echo "$out" | sed -n 's/^runs: job \([0-9]*\).*/\1/p')
planners_job=$(echo "$out" | sed -n 's/.*planners: job \([0-9]*\).*/\1/p')
merge_job=$(echo "$out" | sed -n 's/.*merge: job \([0-9]*\).*/\1/p')
# Requeue task 0, and signal task 1 (as Slurm's --signal does before a time limit),
# once each run has checkpointed.
run_dir() { "$bin" --manifest --out "$work/slurm" "${flags[@]}" | awk -F'\t' -v i="$1" '$1 == "run" && $2 == i {print $3}'; }
run0="$work/slurm/ablation/$(run_dir 0)"
run1="$work/slurm/ablation/$(run_dir 1)"
requeued=no
signalled=no
rows() { echo $(($(wc -l < "$1/episodes.csv") - 1)); }
for _ in $(seq 1200); do
    if [ "$requeued" = no ] && [ -e "$run0/checkpointed" ] && [ ! -e "$run0/done.json" ]; then
        scontrol requeue "${run_job}_0" && requeued="yes, at $(rows "$run0") of 40 episodes"
    fi
    if [ "$signalled" = no ] && [ -e "$run1/checkpointed" ] && [ ! -e "$run1/done.json" ]; then
        # One attempt (scancel may say "can not be altered now" and still deliver it).
        at=$(rows "$run1")
        scancel --signal=USR1 --batch "${run_job}_1" 2>/dev/null || true
        signalled="sent at $at of 40 episodes"
    fi
    [ "$requeued" != no ] && [ "$signalled" != no ] && break
    [ -e "$run0/done.json" ] && [ "$requeued" = no ] && requeued="no: the run finished first"
    [ -e "$run1/done.json" ] && [ "$signalled" = no ] && signalled="no: the run finished first"
    sleep 0.05
done
echo "requeue of ${run_job}_0: $requeued"
echo "USR1 to ${run_job}_1: $signalled"
for _ in $(seq 3000); do
    squeue -h -j "$merge_job" 2>/dev/null | grep -q . || break
    sleep 0.2
done
state=$(scontrol show job -o "$merge_job" 2>/dev/null | grep -o 'JobState=[A-Z]*' | cut -d= -f2 || true)
echo "merge job $merge_job: ${state:-gone}"
# What accounting recorded for every task (slurmdbd; -D lists each requeued attempt).
# The job's record reaches slurmdbd a moment after it ends: wait for the merge's.
for _ in $(seq 100); do
    sacct -n -P -j "$merge_job" --format=State 2>/dev/null | grep -q . && break
    sleep 0.2
done
sacct -D -j "$run_job,$planners_job,$merge_job" --format=JobID%14,JobName%16,State%11,Elapsed,MaxRSS,ExitCode
stops=$(grep -c "stopped by a signal" "$work/slurm-airis-run-${run_job}_1.out" || true)
echo "task ${run_job}_1: stopped by the signal $stops time(s), then requeued itself"
[ "$signalled" = no ] || [ "${signalled#no}" != "$signalled" ] || [ "$stops" -ge 1 ] || { echo "test-local: the signalled run never stopped" >&2; exit 1; }
[ "${state:-}" = COMPLETED ] || { cat "$work"/slurm-airis-merge-*.out >&2; echo "test-local: the merge job did not complete" >&2; exit 1; }
slurm_s=$((SECONDS - t0))
# The same study by the study example alone.
"$bin" "${flags[@]}" --jobs 2 --quiet --out "$work/alone" > "$work/alone.log"
diffs=0
for d in "$work/alone/ablation"/*/; do
    name=$(basename "$d")
    [ -f "$d/done.json" ] || continue
    # (updates.csv is left out: its rollout_s and update_s columns are wall times.)
    for f in episodes.csv eval.csv trajectory.csv; do
        cmp -s "$d/$f" "$work/slurm/ablation/$name/$f" || { echo "differs: $name/$f"; diffs=$((diffs + 1)); }
    done
done
for f in "$work/alone/ablation/planners"/*; do
    cmp -s "$f" "$work/slurm/ablation/planners/$(basename "$f")" || { echo "differs: planners/$(basename "$f")"; diffs=$((diffs + 1)); }
done
# summary.md: the wall-time column (the last of each scenario's first table) is the one
# machine-dependent cell.
wall() { awk '/wall time per 100 episodes/ {t = 1} /^$/ {t = 0} t && /^\| / {sub(/\| [^|]* \|$/, "| - |")} {print}' "$1"; }
if ! diff <(wall "$work/alone/ablation/summary.md") <(wall "$work/slurm/ablation/summary.md") >/dev/null; then
    echo "differs: summary.md"; diffs=$((diffs + 1))
fi
runs=$(ls "$work/alone/ablation"/*/done.json | wc -l)
echo "compared $runs run folders x 3 logs, the planners' files and summary.md: $diffs differences"
echo "test-local: the Slurm study took ${slurm_s} s (submit to merge), the whole test $((SECONDS - t0)) s"
[ "$diffs" = 0 ]
