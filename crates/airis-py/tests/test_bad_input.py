"""Bad input raises ValueError naming the field; nothing panics."""

import numpy as np
import pytest

import airis


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"horizon": 0}, "horizon"),
        ({"horizont": 10}, "horizont"),
        ({"users": 0}, "users"),
        ({"users": 9}, "users"),
        ({"users": "3"}, "users"),
        ({"phase_mode": "sometimes"}, "phase_mode"),
        ({"channel": {"rows": 0}}, "rows"),
        ({"channel": {"bogus": 1}}, "bogus"),
        ({"penalty": float("nan")}, "penalty"),
        ({"users_m": [[1.0, 2.0]]}, "users_m"),
        ({"max_displacement_m": -3.0}, "max_displacement_m"),
        # A tagged model switched from a dict starts from its own fields: log-distance's
        # `exponent` is unknown to UMi, named, not merged in silently.
        ({"channel": {"pathloss": {"model": "umi_street_canyon", "exponent": 2.0}}}, "exponent"),
        ({"users": 2, "users_m": [[305.0, 205.0]]}, "users=2"),
    ],
)
def test_bad_config_fields_raise(kwargs, field):
    with pytest.raises(ValueError, match=field):
        airis.UavIrsEnv(**kwargs)


def test_bad_config_arguments_raise(tmp_path):
    with pytest.raises(ValueError, match="config"):
        airis.UavIrsEnv(42)
    with pytest.raises(ValueError, match="missing.toml"):
        airis.UavIrsEnv(tmp_path / "missing.toml")
    (tmp_path / "bad.toml").write_text("horizon = \n")
    with pytest.raises(ValueError, match="bad.toml"):
        airis.UavIrsEnv(tmp_path / "bad.toml")
    with pytest.raises(ValueError, match="render_mode: 'ansi': must be None, 'rgb_array' or 'human'"):
        airis.UavIrsEnv(render_mode="ansi")
    with pytest.raises(ValueError, match="render_mode"):
        airis.PendulumEnv(render_mode="human")


def test_bad_actions_raise():
    env = airis.UavIrsEnv()
    with pytest.raises(ValueError, match="call reset"):
        env.step([0.0, 0.0, 0.0])
    env.reset(seed=0)
    with pytest.raises(ValueError, match="length 2, expected 3"):
        env.step([0.0, 0.0])
    with pytest.raises(ValueError, match=r"action\[1\] = NaN"):
        env.step([0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match="inf"):
        env.step([np.inf, 0.0, 0.0])
    with pytest.raises(ValueError):
        env.step("up")
    # The env is still usable after the errors.
    assert np.isfinite(env.step([0.1, 0.0, 0.0])[1])


def test_bad_seeds_and_options_raise():
    env = airis.UavIrsEnv()
    for seed in [-1, 2**64, 1.5]:
        with pytest.raises((ValueError, TypeError)):
            env.reset(seed=seed)
    with pytest.raises(ValueError, match="options"):
        env.reset(seed=0, options={"start": 1})


def test_pendulum_rejects_scenario_and_state_of_wrong_env():
    with pytest.raises(ValueError, match="pendulum_state"):
        _ = airis.UavIrsEnv()._core.pendulum_state()
