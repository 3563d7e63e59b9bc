#!/usr/bin/env bash
# Runs after every shard of a study (submit.sh makes it depend on the array job):
# draws the figures and tables from the merged run folders under $AIRIS_OUT, and,
# with $AIRIS_EXPORT set, exports the finished runs as committed results.
#SBATCH --job-name=airis-plot
#SBATCH --cpus-per-task=1
#SBATCH --mem=4G
#SBATCH --time=01:00:00
#SBATCH --output=slurm-%x-%j.out
set -euo pipefail
study="${1:?usage: plot.sbatch STUDY [study flags...]}"
shift
: "${AIRIS_OUT:=runs}"
bin="${AIRIS_BIN:-target/release/examples/$study}"
export_flag=()
[ -n "${AIRIS_EXPORT:-}" ] && export_flag=(--export "$AIRIS_EXPORT")
exec "$bin" --plot-only --out "$AIRIS_OUT" ${export_flag[@]+"${export_flag[@]}"} "$@"
