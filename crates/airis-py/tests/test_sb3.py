"""Stable-Baselines3 through :class:`airis.sb3.VecEnv` (skipped without SB3)."""

import gymnasium as gym
import numpy as np
import pytest

sb3 = pytest.importorskip("stable_baselines3")
torch = pytest.importorskip("torch")

import airis  # noqa: E402
import airis.sb3  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.env_util import make_vec_env  # noqa: E402
from stable_baselines3.common.evaluation import evaluate_policy  # noqa: E402
from stable_baselines3.common.vec_env import VecMonitor  # noqa: E402

# Short episodes, so that a few hundred steps cross several episode ends.
HORIZON = 40


def ppo(venv, seed=0, **kw):
    torch.set_num_threads(1)
    return PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=2, seed=seed, device="cpu", **kw)


def test_ppo_learns_the_same_bit_for_bit_through_vecenv_as_through_dummyvecenv():
    dummy = make_vec_env("airis/UavIrs-v0", n_envs=4, env_kwargs={"dtype": np.float32, "horizon": HORIZON})
    native = VecMonitor(airis.sb3.VecEnv(4, horizon=HORIZON))
    a, b = ppo(dummy).learn(4 * 64 * 3), ppo(native).learn(4 * 64 * 3)
    for (name, p), (_, q) in zip(a.policy.state_dict().items(), b.policy.state_dict().items()):
        assert torch.equal(p, q), name
    # Both saw the same episodes (3 x 64 steps x 4 copies over 40-slot episodes).
    ra = [e["r"] for e in a.ep_info_buffer]
    rb = [e["r"] for e in b.ep_info_buffer]
    assert len(ra) == len(rb) == 16 and np.allclose(ra, rb, atol=1e-5)  # Monitor rounds to 6 places, VecMonitor sums float32


def test_the_vecenv_follows_sb3s_conventions():
    venv = airis.sb3.VecEnv(3, horizon=5, infos=True)
    venv.seed(7)
    obs = venv.reset()
    single = airis.UavIrsEnv(horizon=5, dtype=np.float32)
    assert obs.dtype == np.float32 and np.array_equal(obs[2], single.reset(seed=9)[0])
    for t in range(5):
        obs, rewards, dones, infos = venv.step(np.zeros((3, 3), dtype=np.float32))
        assert rewards.dtype == np.float32 and "rates_mbps" in infos[0]
    assert dones.all() and all(i["TimeLimit.truncated"] for i in infos)
    assert infos[0]["terminal_observation"].shape == (5,)
    assert venv.get_attr("render_mode") == [None] * 3 and venv.env_is_wrapped(VecMonitor) == [False] * 3
    assert venv.get_attr("config", indices=[0])[0]["horizon"] == 5
    with pytest.raises(AttributeError, match="set_attr"):
        venv.set_attr("horizon", 3)


def test_ppo_trains_through_the_vecenv():
    """A learning result: SB3 PPO, 60k steps through VecEnv on the paper's single-user
    scenario, beats its own untrained policy on 10 held-out episodes."""
    venv = VecMonitor(airis.sb3.VecEnv(8))
    model = PPO("MlpPolicy", venv, n_steps=256, batch_size=256, seed=0, device="cpu")
    torch.set_num_threads(1)
    evaluation = VecMonitor(airis.sb3.VecEnv(2))
    evaluation.seed(10_000)
    before, _ = evaluate_policy(model, evaluation, n_eval_episodes=10, deterministic=True)
    model.learn(60_000)
    evaluation.seed(10_000)
    after, _ = evaluate_policy(model, evaluation, n_eval_episodes=10, deterministic=True)
    assert after > before + 1.0, (before, after)


def test_float64_observations_do_not_alias_the_next_step():
    venv = airis.sb3.VecEnv(2, dtype=np.float64)
    first = venv.reset()
    kept = first.copy()
    venv.step(np.ones((2, 3)))
    assert np.array_equal(first, kept), "the step overwrote an observation SB3 still holds"
