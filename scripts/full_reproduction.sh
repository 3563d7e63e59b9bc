#!/usr/bin/env bash
# The paper's studies at its budget (3000 episodes x 3 seeds), one after another,
# resumable: rerun it after an interruption and every run continues from its
# checkpoint; finished runs are skipped. Each finished study is exported to results/.
#   scripts/full_reproduction.sh [STUDY ...]     (default: all five)
# Environment: JOBS (parallel runs, default 2), OUT (run folders, default runs/full).
set -euo pipefail
cd "$(dirname "$0")/.."
: "${JOBS:=2}" "${OUT:=runs/full}"
studies=("$@")
[ ${#studies[@]} -gt 0 ] || studies=(ablation single_user multi_user irs_elements user_count)
cargo build --release --examples
for s in "${studies[@]}"; do
  if [ "$s" = single_user ] && [ -d "$OUT/ablation" ]; then
    # EPPO, PPO, PPO+PC and PPO+NECSA on one user are the ablation's runs (same
    # configs, scenario and seeds): reuse the finished ones.
    mkdir -p "$OUT/single_user"
    for v in eppo ppo ppo_pc ppo_necsa; do
      for d in "$OUT"/ablation/"${v}"__single_user__s*; do
        [ -f "$d/done.json" ] && [ ! -e "$OUT/single_user/$(basename "$d")" ] && cp -r "$d" "$OUT/single_user/"
      done
    done
  fi
  if [ "$s" = multi_user ] && [ -d "$OUT/user_count" ]; then
    # EPPO with 2 to 5 users is user_count's grid (same config, scenarios and seeds).
    mkdir -p "$OUT/multi_user"
    for d in "$OUT"/user_count/eppo__*_users__s*; do
      [ -f "$d/done.json" ] && [ ! -e "$OUT/multi_user/$(basename "$d")" ] && cp -r "$d" "$OUT/multi_user/"
    done
  fi
  echo "== $s ($(date -u +%FT%TZ))"
  "target/release/examples/$s" --full --seeds 3 --jobs "$JOBS" --out "$OUT" --quiet --export results
done
