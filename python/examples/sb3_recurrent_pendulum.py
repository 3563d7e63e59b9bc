"""sb3-contrib's RecurrentPPO on Pendulum-v1 with the settings of airis's
``ppo_pendulum`` example, timed: the reference for airis's recurrent PPO speed
(``cargo run --release -p airis-rl --example ppo_pendulum -- --actor lstm --steps
20480 --seed 0``; ``docs/performance.md``, "Recurrent actors").

Settings (both sides): 4 envs x 1024 steps per rollout, 10 epochs, minibatch 64 steps,
lr 1e-3 (airis anneals it linearly to 0, as here), gamma 0.9, GAE 0.95, clip 0.2, no
entropy bonus, value coefficient 0.5, max grad norm 0.5, Adam epsilon 1e-8
(PyTorch's), 64-unit LSTM actor and 64 x 64 tanh MLPs, a critic without LSTM, one
torch thread, 20,480 steps. airis trains on chunks of 16 steps; sb3-contrib splits
each minibatch at episode starts and pads. Each prints its training wall time and
the mean return of 10 deterministic evaluation episodes.

    pip install torch sb3-contrib gymnasium

    python python/examples/sb3_recurrent_pendulum.py [--seed 0] [--threads 1]
"""

from __future__ import annotations

import argparse
import time


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=int, default=20_480)
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    a = p.parse_args()
    import gymnasium as gym
    import torch
    from sb3_contrib import RecurrentPPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.evaluation import evaluate_policy

    torch.set_num_threads(a.threads)
    env = make_vec_env("Pendulum-v1", n_envs=4, seed=a.seed)
    lr = 1e-3
    model = RecurrentPPO(
        "MlpLstmPolicy",
        env,
        learning_rate=lambda f: lr * f,
        n_steps=1024,
        batch_size=64,
        n_epochs=10,
        gamma=0.9,
        gae_lambda=0.95,
        clip_range=0.2,
        ent_coef=0.0,
        vf_coef=0.5,
        max_grad_norm=0.5,
        policy_kwargs=dict(
            lstm_hidden_size=64,
            n_lstm_layers=1,
            net_arch=dict(pi=[64, 64], vf=[64, 64]),
            shared_lstm=False,
            enable_critic_lstm=False,
            optimizer_kwargs=dict(eps=1e-8),
        ),
        seed=a.seed,
        device="cpu",
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=a.steps)
    wall = time.perf_counter() - t0
    mean, _ = evaluate_policy(model, gym.make("Pendulum-v1"), n_eval_episodes=10, deterministic=True)
    print(f"sb3-contrib RecurrentPPO pendulum: seed {a.seed} steps {a.steps} wall {wall:.2f} s, torch threads {torch.get_num_threads()}, eval {mean:.1f}")


if __name__ == "__main__":
    main()
