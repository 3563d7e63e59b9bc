"""Geometry from Python: the city's buildings, batched line-of-sight queries and the
rate with the blockage counted, against the Rust trace."""

import json

import numpy as np
import pytest

import airis
from conftest import REPO, run_trace

HELSINKI = str(REPO / "configs" / "scenarios" / "helsinki_five_users.toml")
# A deterministic channel (no fading draw), so that physics.rate and the env agree to the bit.
LOS_ONLY = {"channel": {"fading": {"model": "los_only"}}}


def rust_steps(tmp_path, config, seed, steps=120):
    """The Rust trace of a noisy flight toward the source's side of the city and back,
    climbing, so that both hops are seen clear and blocked."""
    rng = np.random.default_rng(seed)
    drift = np.where(np.arange(steps)[:, None] < steps // 2, [-0.5, -0.4, 0.4], [0.5, 0.4, -0.2])
    actions = np.clip(drift + rng.uniform(-0.5, 0.5, (steps, 3)), -1, 1)
    (tmp_path / "a.csv").write_text("\n".join(",".join(repr(float(v)) for v in a) for a in actions) + "\n")
    (tmp_path / "s.json").write_text(json.dumps(config))
    text = run_trace(["--env", "uav-irs", "--config", str(tmp_path / "s.json"), "--actions", str(tmp_path / "a.csv"), "--seed", str(seed), "--steps", str(steps)])
    return [json.loads(line) for line in text.splitlines()]


def scenario(base):
    """The scenario as a full dict (a file becomes its fields), with the deterministic channel."""
    cfg = airis.UavIrsEnv(base).config
    cfg["channel"]["fading"] = {"model": "los_only"}
    return cfg


@pytest.mark.parametrize("base", [{"users_m": [[305.0, 205.0], [105.0, 305.0], [505.0, 505.0]]}, HELSINKI], ids=["boxes", "helsinki"])
def test_line_of_sight_and_the_blocked_rate_equal_the_rust_trace(tmp_path, base):
    cfg = scenario(base)
    lines = rust_steps(tmp_path, cfg, seed=4)
    city = airis.City(cfg)
    uav = np.array([ln["info"]["uav_m"] for ln in lines])
    users = np.array([ln["info"]["users_m"] for ln in lines])  # (T, U, 3), on the ground
    t, u = users.shape[:2]
    ground = users.reshape(-1, 3)
    aloft = np.repeat(uav, u, axis=0)
    user_los = city.line_of_sight(ground, aloft).reshape(t, u)
    source_los = city.line_of_sight(city.source_m, uav)
    assert user_los.tolist() == [ln["info"]["user_los"] for ln in lines]
    assert source_los.tolist() == [ln["info"]["source_los"] for ln in lines]
    # The trace must see both outcomes, or the comparison proves little (Helsinki's
    # source is on a rooftop, in view of the whole flight band).
    assert 0 < user_los.sum() < user_los.size
    rates = airis.physics.rate(city.source_m, aloft, ground, channel=cfg["channel"], city=city) / 1e6
    # A reset's info reports no rate (no slot has been served yet): the steps only.
    steps = np.array(["reward" in ln for ln in lines])
    assert rates.reshape(t, u)[steps].tolist() == [ln["info"]["rates_mbps"] for ln in lines if "reward" in ln]
    blocked = ~(np.repeat(source_los, u) & user_los.ravel())
    assert 0 < blocked.sum() < blocked.size
    assert (rates[blocked] == 0).all() and (rates[~blocked] > 0).all()
    # The env's own query agrees with the city's.
    env = airis.UavIrsEnv(cfg)
    assert np.array_equal(env.line_of_sight(ground, aloft), user_los.ravel())


def test_the_city_has_the_envs_buildings_and_answers_batches():
    env = airis.UavIrsEnv()
    city = airis.City.of(env)
    assert city.geometry == env.city and len(city.geometry["boxes"]) == 72
    b = city.geometry["boxes"][0]
    centre = (np.array(b["min"]) + np.array(b["max"])) / 2
    # Through a building's centre: blocked; high above the roofs: clear; (3,) broadcasts.
    through = city.line_of_sight(centre, centre + [0, 0, 500.0])
    assert through.tolist() == [False]
    above = city.line_of_sight([[0.0, 0.0, 200.0], [10.0, 10.0, 200.0]], [600.0, 600.0, 200.0])
    assert above.tolist() == [True, True]
    big = np.random.default_rng(0).uniform([0, 0, 0], [600, 600, 120], (10_000, 3))
    out = city.line_of_sight(big, [300.0, 300.0, 100.0])
    assert out.shape == (10_000,) and out.dtype == bool and 0 < out.sum() < 10_000
    helsinki = airis.City(HELSINKI)
    assert len(helsinki.geometry["prisms"]) > 100 and helsinki.geometry["streets"]


def test_bad_segments_and_los_arguments_raise_naming_them():
    city = airis.City()
    with pytest.raises(ValueError, match=r"a\[1\]"):
        city.line_of_sight([[0, 0, 0], [np.nan, 0, 0]], [1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="b"):
        city.line_of_sight(np.zeros((3, 3)), np.ones((2, 3)))
    with pytest.raises(ValueError, match=r"shape"):
        city.line_of_sight(np.zeros((2, 2)), np.ones((2, 2)))
    with pytest.raises(ValueError, match="los"):
        airis.physics.rate([0, 0, 25.0], [300, 200, 100.0], [305, 205, 0.0], city=city, los=(True, True))
    with pytest.raises(ValueError, match="city"):
        airis.physics.rate([0, 0, 25.0], [300, 200, 100.0], [305, 205, 0.0], city="paris")
    # Explicit flags: a blocked hop has no link under log-distance, an NLoS one under UMi.
    r = airis.physics.rate([-200, 0, 25.0], [300, 200, 100.0], [305, 205, 0.0], los=(True, [False]))
    assert r.tolist() == [0.0]
    umi = airis.physics.rate([-200, 0, 25.0], [300, 200, 100.0], [305, 205, 0.0], los=(True, False), channel={"pathloss": {"model": "umi_street_canyon"}})
    assert umi[0] > 0
