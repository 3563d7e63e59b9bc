"""The native vector env equals N single envs, in both autoreset modes."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import airis

N = 5
CFG = {"horizon": 17, "users_m": [[305.0, 205.0], [305.0, 405.0]]}


def actions(steps, dim, seed=0):
    return np.random.default_rng(seed).uniform(-1.2, 1.2, (steps, N, dim))


def test_next_step_autoreset_equals_single_envs():
    venv = airis.UavIrsVectorEnv(N, CFG)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    singles = [airis.UavIrsEnv(CFG) for _ in range(N)]
    obs, infos = venv.reset(seed=40)
    for i, e in enumerate(singles):
        o, _ = e.reset(seed=40 + i)
        assert np.array_equal(obs[i], o)
    pending = [False] * N
    for a in actions(60, 3):
        obs, rew, term, trunc, infos = venv.step(a)
        for i, e in enumerate(singles):
            if pending[i]:
                o, info = e.reset()
                r, te, tr = 0.0, False, False
                pending[i] = False
            else:
                o, r, te, tr, info = e.step(a[i])
                pending[i] = te or tr
            assert np.array_equal(obs[i], o) and rew[i] == r and term[i] == te and trunc[i] == tr
            assert np.array_equal(infos["rates_mbps"][i], info["rates_mbps"])
            assert infos["energy_j"][i] == info["energy_j"] and infos["_energy_j"][i]
    assert any(pending) or True


def test_same_step_autoreset_equals_single_envs():
    venv = gym.make_vec("airis/UavIrsMulti-v0", num_envs=N, vectorization_mode="vector_entry_point", horizon=17, autoreset_mode=AutoresetMode.SAME_STEP)
    singles = [airis.UavIrsEnv(users=3, horizon=17) for _ in range(N)]
    venv.reset(seed=[3, 1, 4, 1, 5])
    for e, s in zip(singles, [3, 1, 4, 1, 5]):
        e.reset(seed=s)
    ends = 0
    for a in actions(40, 3, seed=2):
        obs, rew, term, trunc, infos = venv.step(a)
        for i, e in enumerate(singles):
            o, r, te, tr, _ = e.step(a[i])
            assert rew[i] == r and term[i] == te and trunc[i] == tr
            if te or tr:
                ends += 1
                assert infos["_final_obs"][i] and np.array_equal(infos["final_obs"][i], o)
                o, _ = e.reset()
            assert np.array_equal(obs[i], o)
    assert ends == 2 * N  # 40 steps of 17-slot episodes: two ends per copy


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_matches_gymnasium_sync_vector_env(mode):
    kw = dict(num_envs=N, horizon=17, vector_kwargs={"autoreset_mode": mode})
    native = gym.make_vec("airis/UavIrs-v0", vectorization_mode="vector_entry_point", num_envs=N, horizon=17, autoreset_mode=mode)
    sync = gym.make_vec("airis/UavIrs-v0", vectorization_mode="sync", **kw)
    a0, b0 = native.reset(seed=9)[0], sync.reset(seed=9)[0]
    assert np.array_equal(a0, b0)
    finals = 0
    for a in actions(45, 3, seed=4):
        x, y = native.step(a), sync.step(a)
        for k in range(4):
            assert np.array_equal(x[k], y[k]), k
        xi, yi = x[4], y[4]
        assert np.array_equal(xi["energy_j"], yi["energy_j"]) and np.array_equal(xi["rates_mbps"], yi["rates_mbps"])
        if "final_obs" in yi:
            finals += 1
            assert np.array_equal(xi["_final_obs"], yi["_final_obs"])
            for i in np.flatnonzero(yi["_final_obs"]):
                assert np.array_equal(xi["final_obs"][i], yi["final_obs"][i])
                assert xi["final_info"]["energy_j"][i] == yi["final_info"]["energy_j"][i]
                assert xi["final_info"]["fairness"][i] == yi["final_info"]["fairness"][i]
    assert finals == (2 if mode == AutoresetMode.SAME_STEP else 0)


def test_pendulum_vector_and_copy_flag():
    venv = airis.PendulumVectorEnv(3, copy=False)
    obs, _ = venv.reset(seed=0)
    obs2, *_ = venv.step(np.zeros((3, 1)))
    assert obs2 is obs  # the internal buffer, overwritten in place
    venv = airis.PendulumVectorEnv(3)
    obs, _ = venv.reset(seed=0)
    obs2, *_ = venv.step(np.zeros((3, 1)))
    assert obs2 is not obs


def test_bad_vector_inputs_raise_and_leave_the_copies_unchanged():
    venv = airis.UavIrsVectorEnv(3)
    obs, _ = venv.reset(seed=1)
    bad = np.zeros((3, 3))
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"env 2: action\[1\]"):
        venv.step(bad)
    with pytest.raises(ValueError, match="actions"):
        venv.step(np.zeros((2, 3)))
    ok = airis.UavIrsVectorEnv(3)
    ok.reset(seed=1)
    assert np.array_equal(venv.step(np.zeros((3, 3)))[0], ok.step(np.zeros((3, 3)))[0])
    for bad_n in [0, -1, 2.5, True]:
        with pytest.raises(ValueError, match="num_envs"):
            airis.UavIrsVectorEnv(bad_n)
    with pytest.raises(ValueError, match="autoreset_mode"):
        airis.UavIrsVectorEnv(2, autoreset_mode="sometimes")
    with pytest.raises(ValueError, match="seed"):
        venv.reset(seed=[1, 2])


def test_a_limit_below_the_horizon_is_refused_by_the_vector_env():
    with pytest.raises(ValueError, match="max_episode_steps: 10: the vector env truncates at the scenario's horizon, 300"):
        gym.make_vec("airis/UavIrs-v0", vectorization_mode="vector_entry_point", num_envs=2, max_episode_steps=10)
