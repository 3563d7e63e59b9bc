#!/usr/bin/env bash
# Issue 28's diagnostics: PPO+PC (configs/ppo_pc.toml) at the paper's budget (3000
# episodes) on the single-user scenario with the paper's observation and action, and
# with each extension (configs/scenarios/{obs_*,velocity*}.toml), seeds 1 to 5, each
# evaluated at the end on the 20 held-out episodes; then the table of
# docs/reproduction.md ("Closing the gap"). SETTINGS picks the scenarios.
# Resumable: a finished run is skipped. About 3 min per run on one core.
#   scripts/diag/observation.sh [OUT]   (default runs/diag_observation)
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-runs/diag_observation}
cargo build --release -p airis-study --bin airis-run
run() {
  local sc=$1 seed=$2 file=configs/scenarios/$1.toml
  [ "$sc" = paper ] && file=""
  target/release/airis-run --variant configs/ppo_pc.toml ${file:+--scenario "$file"} --seed "$seed" \
    --episodes 3000 --eval-every 0 --out "$out/${sc}_s$seed" > /dev/null
}
export -f run; export out
settings=${SETTINGS:-paper obs_relative obs_los obs_relative_los velocity velocity_relative_los}
for sc in $settings; do for s in 1 2 3 4 5; do echo "$sc $s"; done; done \
  | xargs -P "${JOBS:-2}" -n 2 bash -c 'run "$0" "$1"'
python3 scripts/diag/observation.py "$out" $settings
