#!/usr/bin/env bash
# The paper's studies at its budget (3000 episodes; 10 seeds for the PPO family, 5 for
# DDPG, TD3 and SAC), one after another, resumable: rerun it after an interruption and
# every run continues from its checkpoint; finished runs are skipped. Each finished
# study replaces results/<study> (the old folder is removed first, so that no run of an
# earlier grid stays beside the new ones).
#   scripts/full_reproduction.sh [STUDY ...]     (default: all six)
# Environment: JOBS (parallel runs, default 2), OUT (run folders, default runs/full),
# SEEDS (default 10), OFFPOLICY_SEEDS (default 5), BIN (the study binaries; default:
# build them into target/release/examples; name a frozen copy to keep rebuilding the
# tree while the studies run).
#   scripts/full_reproduction.sh --save STUDY    saves the finished runs of an unfinished
#     study to results/in_progress/STUDY (compressed, as committed results), so that
#     a session on a fresh machine resumes from them; the next run of STUDY copies
#     them back into OUT, and its export removes results/in_progress/STUDY.
set -euo pipefail
cd "$(dirname "$0")/.."
: "${JOBS:=2}" "${OUT:=runs/full}" "${SEEDS:=10}" "${OFFPOLICY_SEEDS:=5}" "${BIN:=}"
save=
if [ "${1:-}" = --save ]; then
  save=$2
  shift 2
fi
studies=("$@")
[ ${#studies[@]} -gt 0 ] || [ -n "$save" ] || studies=(ablation user_count irs_elements single_user multi_user planner_gap)
if [ -z "$BIN" ]; then
  cargo build --release --examples
  BIN=target/release/examples
fi
# unpack SRC DST: the committed runs of SRC, decompressed, into DST (scripts/unpack.sh).
. "$(dirname "$0")/unpack.sh"
# Copies the finished runs `from/<variant>__<scenario>__s*` into study `to`: the same
# config, scenario and seeds, so trained once. On a machine where study `from` has
# not run, its committed results (results/<from>) stand in for its run folder.
reuse() {
  local from=$1 to=$2 pattern=$3
  [ -d "$OUT/$from" ] || unpack "results/$from" "$OUT/$from"
  [ -d "$OUT/$from" ] || return 0
  mkdir -p "$OUT/$to"
  for d in "$OUT/$from"/$pattern; do
    [ -f "$d/done.json" ] && [ ! -e "$OUT/$to/$(basename "$d")" ] && cp -r "$d" "$OUT/$to/"
  done
  # The planners' files of the scenarios both studies share (each is kept only where
  # its identity, the scenario and the search effort, matches; run_planners checks).
  if [ -d "$OUT/$from/planners" ]; then
    mkdir -p "$OUT/$to/planners"
    cp -n "$OUT/$from/planners"/* "$OUT/$to/planners/"
  fi
  return 0
}
flags=(--full --seeds "$SEEDS" --offpolicy-seeds "$OFFPOLICY_SEEDS" --jobs "$JOBS" --out "$OUT")
if [ -n "$save" ]; then
  "$BIN/$save" "${flags[@]}" --plot-only --export results/in_progress
  exit 0
fi
for s in "${studies[@]}"; do
  # The finished runs that an earlier session saved with --save.
  unpack "results/in_progress/$s" "$OUT/$s"
  case $s in
    # EPPO, PPO, PPO+PC and PPO+NECSA on one user are the ablation's runs.
    single_user) for v in eppo ppo ppo_pc ppo_necsa; do reuse ablation single_user "${v}__single_user__s*"; done ;;
    # EPPO with 2 to 5 users is user_count's grid.
    multi_user) reuse user_count multi_user "eppo__*_users__s*" ;;
    # EPPO and PPO+PC on one user, with the planners, are single_user's.
    planner_gap)
      for v in eppo ppo_pc; do reuse single_user planner_gap "${v}__single_user__s*"; done ;;
  esac
  echo "== $s ($(date -u +%FT%TZ))"
  "$BIN/$s" "${flags[@]}" --quiet
  rm -rf "results/$s"
  "$BIN/$s" "${flags[@]}" --plot-only --export results
  rm -rf "results/in_progress/$s"
  echo "== $s exported ($(date -u +%FT%TZ))"
done
