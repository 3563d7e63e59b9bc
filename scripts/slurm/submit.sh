#!/usr/bin/env bash
# Submits a study as a Slurm array of shards plus a dependent plotting job.
#   scripts/slurm/submit.sh STUDY TASKS [study flags...]
#   scripts/slurm/submit.sh ablation 24 --full --seeds 3
# Environment: AIRIS_OUT (shared run folder, default runs), AIRIS_EXPORT (export the
# finished runs there, e.g. results), AIRIS_BIN (the study binary).
set -euo pipefail
cd "$(dirname "$0")/../.."
study="${1:?usage: submit.sh STUDY TASKS [study flags...]}"
tasks="${2:?usage: submit.sh STUDY TASKS [study flags...]}"
shift 2
cargo build --release --examples
array=$(sbatch --parsable --array="0-$((tasks - 1))" scripts/slurm/study.sbatch "$study" "$@")
plot=$(sbatch --parsable --dependency="afterok:${array}" scripts/slurm/plot.sbatch "$study" "$@")
echo "shards: job $array ($tasks tasks); plot: job $plot (after all shards)"
