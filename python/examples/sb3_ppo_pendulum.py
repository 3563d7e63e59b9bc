"""Stable-Baselines3's PPO on Pendulum-v1 with the settings of airis's ``ppo_pendulum``
example, timed: the reference for airis's feed-forward PPO speed
(``cargo run --release -p airis-rl --example ppo_pendulum``; ``docs/performance.md``).

Settings (both sides): 4 envs x 1024 steps per rollout, 10 epochs, minibatch 64,
lr 1e-3 annealed linearly to 0, gamma 0.9, GAE 0.95, clip 0.2, advantage
normalisation, no entropy bonus, value coefficient 0.5, max grad norm 0.5, Adam
epsilon 1e-8, 64 x 64 tanh MLPs (separate actor and critic), log-std init 0, no
observation or reward normalisation, 102,400 steps, one torch thread. Prints the
training wall time and the mean return of 10 deterministic evaluation episodes.

    pip install torch stable-baselines3 gymnasium
    python python/examples/sb3_ppo_pendulum.py [--seed 1] [--threads 1]
"""

from __future__ import annotations

import argparse
import time


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--steps", type=int, default=102_400)
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    a = p.parse_args()

    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.evaluation import evaluate_policy

    torch.set_num_threads(a.threads)
    env = make_vec_env("Pendulum-v1", n_envs=4, seed=a.seed)
    lr = 1e-3
    model = PPO(
        "MlpPolicy",
        env,
        n_steps=1024,
        batch_size=64,
        n_epochs=10,
        learning_rate=lambda progress: lr * progress,
        gamma=0.9,
        gae_lambda=0.95,
        clip_range=0.2,
        ent_coef=0.0,
        vf_coef=0.5,
        max_grad_norm=0.5,
        policy_kwargs=dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=torch.nn.Tanh,
                           log_std_init=0.0, optimizer_kwargs=dict(eps=1e-8)),
        seed=a.seed,
        device="cpu",
        verbose=0,
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=a.steps)
    wall = time.perf_counter() - t0
    mean, _ = evaluate_policy(model, make_vec_env("Pendulum-v1", n_envs=1, seed=10_000), n_eval_episodes=10)
    print(f"sb3 ppo pendulum: seed {a.seed} steps {a.steps} wall {wall:.2f} s => "
          f"{a.steps / wall:.0f} env steps/s; eval mean (10 eps, deterministic) {mean:.1f}")


if __name__ == "__main__":
    main()
