#!/usr/bin/env bash
# The baseline tuning grid of docs/reproduction.md ("Tuning"): every algorithm gets the
# same budget, 3 settings x 2 seeds x 500 episodes on the single-user scenario, on
# tuning seeds (101, 102) that the studies do not use.
#   PPO (learned phases, the family's representative): log_std_init 0, -1, -2
#   SAC: (alpha_init, target_entropy_per_dim) (1, -1), (0.01, -1), (0.01, -2)
#   TD3 and DDPG: exploration_noise 0.05, 0.1, 0.3
# Resumable: a finished run (done.json) is skipped. Usage:
#   scripts/tune.sh [OUT=runs/tuning] [JOBS=2] [EPISODES=500]
# then `python3 scripts/tune_table.py runs/tuning` prints the table.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-runs/tuning}
jobs=${2:-2}
episodes=${3:-500}
cargo build --release -q -p airis-study --bin airis-run
mkdir -p "$out/configs"
setting() { # name base-config extra-lines...
    local name=$1 base=$2
    shift 2
    { sed '/^exploration_noise/d; s/^name = .*/name = "'"$name"'"/' "configs/$base.toml"; printf '%s\n' "$@"; } >"$out/configs/$name.toml"
    if ! grep -q '^exploration_noise' "$out/configs/$name.toml" && grep -q '^\[offpolicy\]' "$out/configs/$name.toml"; then
        echo "exploration_noise = 0.1" >>"$out/configs/$name.toml"
    fi
}
setting "PPO ls0" ppo "log_std_init = 0.0"
setting "PPO ls-1" ppo "log_std_init = -1.0"
setting "PPO ls-2" ppo "log_std_init = -2.0"
setting "SAC a1 h-1" sac "alpha_init = 1.0" "target_entropy_per_dim = -1.0"
setting "SAC a0.01 h-1" sac "alpha_init = 0.01" "target_entropy_per_dim = -1.0"
setting "SAC a0.01 h-2" sac "alpha_init = 0.01" "target_entropy_per_dim = -2.0"
for algo in td3 ddpg; do
    up=$(echo $algo | tr a-z A-Z)
    for n in 0.05 0.1 0.3; do setting "$up n$n" $algo "exploration_noise = $n"; done
done
# Longest first, so the two workers finish together.
ls "$out/configs"/SAC*.toml "$out/configs"/TD3*.toml "$out/configs"/DDPG*.toml "$out/configs"/PPO*.toml |
    while read -r v; do for s in 101 102; do echo "$v|$s"; done; done |
    xargs -P "$jobs" -I{} bash -c '
        v=${1%|*}; s=${1#*|}; d="'"$out"'/$(basename "$v" .toml | tr " ." "__")__s$s"
        [ -f "$d/done.json" ] || ./target/release/airis-run --variant "$v" --seed "$s" --episodes '"$episodes"' --out "$d" --checkpoint-every 0 >/dev/null
    ' _ {}
echo "tuning runs in $out"
