"""Writes pendulum_trace.json: Gymnasium's Pendulum-v1 from a set state.

Run: python3 pendulum_reference.py > pendulum_trace.json (needs gymnasium and numpy).
"""
import json

import gymnasium as gym
import numpy as np

env = gym.make("Pendulum-v1").unwrapped
env.reset(seed=0)
theta, theta_dot = 1.0, -0.5
env.state = np.array([theta, theta_dot])
rows = [{"theta": theta, "theta_dot": theta_dot}]
actions = [0.5, -2.5, 1.0, 2.0, -1.0, 0.0, 3.0, -0.25] * 5
for a in actions:
    obs, r, term, trunc, _ = env.step(np.array([a]))
    rows.append({"action": a, "obs": [float(x) for x in obs], "reward": float(r)})
print(json.dumps(rows))
