"""Cross-check with an independent learner: Stable-Baselines3 PPO on airis/UavIrs-v0.

Trains SB3 PPO with the settings of airis's PPO+PC variant (``configs/ppo_pc.toml``:
2 envs x 600 steps, minibatch 300, 4 epochs, lr 3e-4 annealed to 0, gamma 0.99,
GAE 0.95, clip 0.2, no entropy bonus, value coefficient 0.5, max grad norm 0.5,
64 x 64 tanh MLPs, log-std init -2, reward normalisation, no observation
normalisation) on the paper's single-user scenario with phase control, for
``--episodes`` episodes of 300 slots and ``--seeds`` seeds. Each seed's training
episodes go to ``OUT/sb3_ppo_s<seed>.csv`` (return, mean sum rate in Mbit/s,
energy in J per episode, out-of-box violations).

With ``--airis DIR``, it also reads airis's own PPO+PC runs of the same budget,
``DIR/ppo_pc_s<seed>/episodes.csv`` (made by ``airis-run``, see below), and prints
both side by side: per seed the mean over the last 10% of episodes, then the mean
and 95% t-interval over seeds.

Run (not in CI: torch is large)::

    python3 -m venv .venv-sb3 && .venv-sb3/bin/pip install ./crates/airis-py stable-baselines3 scipy
    for s in 1 2 3; do
      cargo run --release -p airis-study --bin airis-run -- --variant configs/ppo_pc.toml \\
        --seed $s --episodes 300 --out runs/sb3x/ppo_pc_s$s
    done
    .venv-sb3/bin/python python/examples/sb3_ppo.py --episodes 300 --seeds 3 --out runs/sb3x --airis runs/sb3x
"""

from __future__ import annotations

import argparse
import csv
import math
import pathlib
import statistics
import time

import gymnasium as gym
import numpy as np

import airis  # noqa: F401  (registers airis/UavIrs-v0)

HORIZON = 300
FIELDS = ["episode", "return", "rate_mbps", "energy_j", "violations"]


class EpisodeLog(gym.Wrapper):
    """Accumulates each episode's raw return, mean sum rate, energy and violations."""

    def __init__(self, env, rows):
        super().__init__(env)
        self.rows = rows
        self._reset_sums()

    def _reset_sums(self):
        self.ret, self.rate, self.energy, self.viol, self.len = 0.0, 0.0, 0.0, 0, 0

    def reset(self, **kwargs):
        self._reset_sums()
        return self.env.reset(**kwargs)

    def step(self, action):
        obs, r, term, trunc, info = self.env.step(action)
        self.ret += r
        self.rate += info["rate_sum_mbps"]
        self.energy += info["energy_j"]
        self.viol += int(info["violation"])
        self.len += 1
        if term or trunc:
            self.rows.append([len(self.rows), self.ret, self.rate / self.len, self.energy, self.viol])
        return obs, r, term, trunc, info


def train(seed: int, episodes: int, out: pathlib.Path) -> list:
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    torch.set_num_threads(1)  # one core per run, as airis's runs
    rows: list = []
    done = out / f"sb3_ppo_s{seed}.csv"
    if done.exists():
        old = read_airis(done)
        if len(old) >= episodes:
            print(f"SB3 PPO seed {seed}: reusing {done}")
            return old[:episodes]

    def make(i):
        def thunk():
            env = EpisodeLog(gym.make("airis/UavIrs-v0"), rows)
            env.reset(seed=1000 * seed + i)
            return env

        return thunk

    venv = VecNormalize(DummyVecEnv([make(i) for i in range(2)]), norm_obs=False, norm_reward=True, gamma=0.99)
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=600,
        batch_size=300,
        n_epochs=4,
        learning_rate=lambda progress: 3e-4 * progress,
        gamma=0.99,
        gae_lambda=0.95,
        clip_range=0.2,
        ent_coef=0.0,
        vf_coef=0.5,
        max_grad_norm=0.5,
        policy_kwargs=dict(net_arch=[64, 64], log_std_init=-2.0),
        seed=seed,
        device="cpu",
        verbose=0,
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=episodes * HORIZON)
    print(f"SB3 PPO seed {seed}: {len(rows)} episodes in {time.perf_counter() - t0:.1f} s")
    out.mkdir(parents=True, exist_ok=True)
    with open(out / f"sb3_ppo_s{seed}.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(FIELDS)
        w.writerows(rows[:episodes])
    return rows[:episodes]


def read_airis(path: pathlib.Path) -> list:
    with open(path) as f:
        return [
            [int(r["episode"]), float(r["return"]), float(r["rate_mbps"]), float(r["energy_j"]), float(r["violations"])]
            for r in csv.DictReader(f)
        ]


def tail_means(rows: list) -> list:
    """Mean of the last 10% of episodes: return, rate (Mbit/s), energy per slot (J)."""
    k = max(1, len(rows) // 10)
    tail = np.array([r[1:4] for r in rows[-k:]])
    m = tail.mean(axis=0)
    return [m[0], m[1], m[2] / HORIZON]


def ci(values: list) -> str:
    m = statistics.fmean(values)
    if len(values) < 2:
        return f"{m:.3f}"
    # Student's t from scipy, the reference airis_study::stats::t_quantile is tested against.
    from scipy.stats import t

    h = t.ppf(0.975, len(values) - 1) * statistics.stdev(values) / math.sqrt(len(values))
    return f"{m:.3f} ± {h:.3f}"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=300)
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--out", type=pathlib.Path, default=pathlib.Path("runs/sb3x"))
    p.add_argument("--airis", type=pathlib.Path, help="folder of airis-run PPO+PC runs ppo_pc_s<seed>")
    a = p.parse_args()
    if a.episodes < 10 or a.seeds < 1:
        p.error("--episodes must be >= 10 and --seeds >= 1")
    table = {"SB3 PPO": [tail_means(train(s, a.episodes, a.out)) for s in range(1, a.seeds + 1)]}
    if a.airis:
        table["airis PPO+PC"] = [
            tail_means(read_airis(a.airis / f"ppo_pc_s{s}" / "episodes.csv")[: a.episodes]) for s in range(1, a.seeds + 1)
        ]
    print(f"\nLast 10% of {a.episodes} training episodes; per seed, then mean ± 95% interval over {a.seeds} seeds.\n")
    print("| learner | seed | return | rate (Mbit/s) | energy (J/slot) |")
    print("|---|---|---|---|---|")
    for name, per_seed in table.items():
        for s, (r, rate, e) in enumerate(per_seed, 1):
            print(f"| {name} | {s} | {r:.3f} | {rate:.3f} | {e:.1f} |")
        cols = list(zip(*per_seed))
        print(f"| {name} | all | {ci(cols[0])} | {ci(cols[1])} | {ci(cols[2])} |")


if __name__ == "__main__":
    main()
