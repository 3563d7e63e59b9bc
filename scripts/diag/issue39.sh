#!/usr/bin/env bash
# Issue 39's full runs: each setting (a variant of configs/diag or configs/, on the
# single-user scenario or, with a `_5u` suffix, on configs/scenarios/five_users.toml)
# trained for EPISODES episodes (default the paper's 3000) after its teacher, seeds
# SEEDS (default 1 to 5), evaluated every 300 episodes and at the end on the 20
# held-out episodes.
# Resumable: a finished run is skipped.
#   SETTINGS="airis_ppo_cat_dagger airis_ppo_cat_dagger_5u" scripts/diag/issue39.sh [OUT]
#   (default OUT results/diag_issue39)
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-results/diag_issue39}
cargo build --release -p airis-study --bin airis-run
run() {
  local setting=$1 seed=$2 variant=${1%_5u} scenario=""
  [ "$variant" != "$setting" ] && scenario=configs/scenarios/five_users.toml
  local file=configs/diag/$variant.toml
  [ -f "$file" ] || file=configs/$variant.toml
  target/release/airis-run --variant "$file" ${scenario:+--scenario "$scenario"} --seed "$seed" \
    --episodes "${EPISODES:-3000}" --eval-every 300 --out "$out/${setting}_s$seed" > /dev/null
}
export -f run; export out EPISODES
for st in ${SETTINGS:?name the settings}; do for s in ${SEEDS:-1 2 3 4 5}; do echo "$st $s"; done; done \
  | xargs -P "${JOBS:-2}" -n 2 bash -c 'run "$0" "$1"'
