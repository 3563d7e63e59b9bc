"""airis's Pendulum-v1 matches Gymnasium's step by step."""

import gymnasium as gym
import numpy as np

import airis


def test_matches_gymnasium_pendulum_step_by_step():
    ours = airis.PendulumEnv()
    theirs = gym.make("Pendulum-v1").unwrapped
    rng = np.random.default_rng(0)
    for episode in range(3):
        theirs.reset(seed=episode)
        ours.reset(seed=episode)
        ours.state = theirs.state  # Gymnasium draws its start from numpy's RNG
        for t in range(200):
            # float64 actions, so that Gymnasium computes in float64 as we do;
            # some beyond the [-2, 2] torque box, which both clip.
            a = rng.uniform(-2.5, 2.5, (1,))
            o1, r1, te1, tr1, _ = theirs.step(a)
            o2, r2, te2, tr2, _ = ours.step(a)
            tr1 = tr1 or t == 199  # Gymnasium's TimeLimit wrapper truncates at 200
            assert np.allclose(ours.state, theirs.state, rtol=0, atol=1e-9), (episode, t)
            assert np.allclose(o2, o1, rtol=0, atol=1e-6)  # theirs is float32
            assert abs(r1 - r2) <= 1e-9 * max(1.0, abs(r1))
            assert (te1, tr1) == (te2, tr2)


def test_pendulum_spaces_match_gymnasium():
    ours, theirs = airis.PendulumEnv(), gym.make("Pendulum-v1")
    assert np.array_equal(ours.observation_space.low, theirs.observation_space.low)
    assert np.array_equal(ours.observation_space.high, theirs.observation_space.high)
    assert np.array_equal(ours.action_space.low, theirs.action_space.low)
    assert np.array_equal(ours.action_space.high, theirs.action_space.high)
