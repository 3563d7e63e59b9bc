"""Stable-Baselines3 (and sb3-contrib's TQC) on Pendulum-v1 with rl-zoo's settings,
timed: the reference for airis's off-policy speed (``cargo run --release -p airis-rl
--example offpolicy_pendulum -- --algo A``, with ``--learning-starts 10000`` for TD3
and DDPG, ``--gamma 0.99`` for SAC and TQC).

rl-zoo (``hyperparams/{sac,td3,ddpg}.yml``, Pendulum-v1): 20k steps, lr 1e-3; SAC with
256 x 256 networks, batch 256, 100 warm-up steps; TD3 and DDPG with 400 x 300, gamma
0.98, a 200k buffer, 10k warm-up steps and Gaussian action noise 0.1. TQC
(``hyperparams/tqc.yml``): lr 1e-3 and sb3-contrib's defaults: 256 x 256, 2 critics of
25 quantiles, 2 dropped per critic, batch 256, 100 warm-up steps, gamma 0.99.

    pip install torch sb3-contrib gymnasium   # sb3-contrib only for --algo tqc

    python python/examples/sb3_pendulum.py --algo sac [--threads N]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--algo", choices=["sac", "td3", "ddpg", "tqc"], default="sac")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--threads", type=int, default=0, help="torch threads (0: torch's default)")
    a = p.parse_args()
    import torch
    from stable_baselines3 import DDPG, SAC, TD3
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.noise import NormalActionNoise

    if a.threads:
        torch.set_num_threads(a.threads)
    env = gym.make("Pendulum-v1")
    if a.algo == "sac":
        model = SAC("MlpPolicy", env, learning_rate=1e-3, seed=a.seed, device="cpu")
    elif a.algo == "tqc":
        from sb3_contrib import TQC

        model = TQC("MlpPolicy", env, learning_rate=1e-3, seed=a.seed, device="cpu")
    else:
        cls = TD3 if a.algo == "td3" else DDPG
        noise = NormalActionNoise(np.zeros(1), 0.1 * np.ones(1))
        model = cls(
            "MlpPolicy", env, learning_rate=1e-3, gamma=0.98, buffer_size=200_000, learning_starts=10_000,
            action_noise=noise, train_freq=1, gradient_steps=1, policy_kwargs=dict(net_arch=[400, 300]),
            seed=a.seed, device="cpu",
        )
    t0 = time.perf_counter()
    model.learn(total_timesteps=20_000)
    wall = time.perf_counter() - t0
    mean, _ = evaluate_policy(model, env, n_eval_episodes=10, deterministic=True)
    print(f"SB3 {a.algo} pendulum: {wall:.1f} s, torch threads {torch.get_num_threads()}, eval {mean:.1f}")


if __name__ == "__main__":
    main()
