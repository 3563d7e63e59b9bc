"""Steps per second of the airis envs from Python, with Gymnasium's Pendulum-v1 for scale.

Each figure is the median of ``--repeats`` timings of ``--steps`` env steps (for a
vector env, N env steps per call), with actions drawn beforehand, so that only the
env and its binding are timed; episodes reset as they end (the vector envs
autoreset). Install the package in release mode first (``pip install
./crates/airis-py``) and run on a quiet machine::

    python python/examples/benchmark.py [--steps 20000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import airis


def single(env, steps: int, rng) -> float:
    acts = rng.uniform(-1, 1, (steps,) + env.action_space.shape)
    env.reset(seed=0)
    t0 = time.perf_counter()
    for a in acts:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return steps / (time.perf_counter() - t0)


def vector(venv, steps: int, rng) -> float:
    calls = max(1, steps // venv.num_envs)
    acts = rng.uniform(-1, 1, (calls,) + venv.action_space.shape)
    venv.reset(seed=0)
    t0 = time.perf_counter()
    for a in acts:
        venv.step(a)
    return calls * venv.num_envs / (time.perf_counter() - t0)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=20000)
    p.add_argument("--repeats", type=int, default=5)
    a = p.parse_args()
    rng = np.random.default_rng(0)
    cases = [
        ("airis UavIrsEnv (airis/UavIrs-v0, unwrapped)", lambda: single(airis.UavIrsEnv(), a.steps, rng)),
        ("airis UavIrsEnv via gymnasium.make (checker wrappers)", lambda: single(gym.make("airis/UavIrs-v0"), a.steps, rng)),
        ("airis UavIrsEnv, learned phases (action 103)", lambda: single(airis.UavIrsEnv(phase_mode="learned"), a.steps, rng)),
        ("airis UavIrsVectorEnv, N = 8", lambda: vector(airis.UavIrsVectorEnv(8), a.steps, rng)),
        ("airis UavIrsVectorEnv, N = 64", lambda: vector(airis.UavIrsVectorEnv(64), a.steps, rng)),
        ("gymnasium SyncVectorEnv of UavIrsEnv, N = 8", lambda: vector(gym.make_vec("airis/UavIrs-v0", 8, vectorization_mode="sync"), a.steps, rng)),
        ("airis PendulumEnv", lambda: single(airis.PendulumEnv(), a.steps, rng)),
        ("Gymnasium Pendulum-v1 (unwrapped)", lambda: single(gym.make("Pendulum-v1").unwrapped, a.steps, rng)),
        ("Gymnasium Pendulum-v1 via gymnasium.make", lambda: single(gym.make("Pendulum-v1"), a.steps, rng)),
    ]
    print(f"| env | steps/s (median of {a.repeats}) |")
    print("|---|---|")
    for name, run in cases:
        rates = [run() for _ in range(a.repeats)]
        print(f"| {name} | {statistics.median(rates):,.0f} |")


if __name__ == "__main__":
    main()
