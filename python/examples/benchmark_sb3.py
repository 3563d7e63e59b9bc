"""SB3 PPO's steps per second on airis: through ``airis.sb3.VecEnv`` (all N copies
stepped in one native call) against SB3's ``DummyVecEnv`` over ``gymnasium.make``
envs (one Python ``step`` per copy), and the bare env stepping of each.

Both run the same PPO (SB3's defaults, ``n_steps = 2048 / N`` so each update sees
2048 steps, one torch thread, on the CPU), on the paper's single-user scenario with
``float32`` spaces; each figure is the median of ``--repeats`` runs of ``--steps``
steps. PPO's own work (the policy forward pass per step, the updates) is the same in
both, so the gain is bounded by the share of time the envs take. Install the
package in release mode (``pip install ./crates/airis-py``), then on a quiet
machine::

    python python/examples/benchmark_sb3.py [--steps 16384] [--repeats 3] [--envs 1 8 32]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env

import airis
import airis.sb3


def dummy(n: int):
    return make_vec_env("airis/UavIrs-v0", n_envs=n, env_kwargs={"dtype": np.float32})


def native(n: int):
    return airis.sb3.VecEnv(n)


def ppo_rate(make, n: int, steps: int) -> float:
    model = PPO("MlpPolicy", make(n), n_steps=max(8, 2048 // n), batch_size=64, seed=0, device="cpu")
    t0 = time.perf_counter()
    model.learn(steps)
    return steps / (time.perf_counter() - t0)


def env_rate(make, n: int, steps: int) -> float:
    venv = make(n)
    venv.seed(0)
    venv.reset()
    acts = np.random.default_rng(0).uniform(-1, 1, (max(1, steps // n), n, 3)).astype(np.float32)
    t0 = time.perf_counter()
    for a in acts:
        venv.step(a)
    return len(acts) * n / (time.perf_counter() - t0)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=16384, help="env steps per timing (default 16384)")
    p.add_argument("--repeats", type=int, default=3, help="timings per figure; the median is printed (default 3)")
    p.add_argument("--envs", type=int, nargs="+", default=[1, 8, 32], help="numbers of copies (default 1 8 32)")
    args = p.parse_args()
    torch.set_num_threads(1)
    med = lambda f, *a: statistics.median(f(*a) for _ in range(args.repeats))  # noqa: E731
    print(f"airis {airis.__version__}, SB3 {__import__('stable_baselines3').__version__}, torch {torch.__version__} (1 thread)")
    print("| copies | PPO, DummyVecEnv | PPO, airis.sb3.VecEnv | speed-up | env only, DummyVecEnv | env only, VecEnv |")
    print("|---|---|---|---|---|---|")
    for n in args.envs:
        pd, pn = med(ppo_rate, dummy, n, args.steps), med(ppo_rate, native, n, args.steps)
        ed, en = med(env_rate, dummy, n, args.steps * 4), med(env_rate, native, n, args.steps * 4)
        print(f"| {n} | {pd:,.0f} | {pn:,.0f} | {pn / pd:.2f}x | {ed:,.0f} | {en:,.0f} |", flush=True)
    print("(steps per second; medians)")


if __name__ == "__main__":
    main()
