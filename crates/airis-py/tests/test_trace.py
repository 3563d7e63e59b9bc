"""A Python trajectory equals the Rust ``trace`` example's, bit for bit."""

import json

import numpy as np
import pytest

import airis
from conftest import run_trace

SCENARIO = {"horizon": 30, "users_m": [[305.0, 205.0], [305.0, 405.0]], "phase_mode": "learned", "channel": {"rows": 3, "cols": 4}}


def python_trace(env, actions, seed):
    """The trace format's fields, from the Python env."""
    obs, info = env.reset(seed=seed)
    lines = [{"t": 0, "reset": True, "obs": obs.tolist(), "info": info}]
    t = 0
    for a in actions:
        obs, r, term, trunc, info = env.step(np.array(a))
        t += 1
        lines.append({"t": t, "obs": obs.tolist(), "reward": r, "terminated": term, "truncated": trunc, "info": info})
        if term or trunc:
            obs, info = env.reset()
            t = 0
            lines.append({"t": 0, "reset": True, "obs": obs.tolist(), "info": info})
    return lines


@pytest.mark.parametrize("seed", [0, 11])
def test_uav_irs_trajectory_equals_the_rust_trace(tmp_path, seed):
    rng = np.random.default_rng(seed)
    # 70 steps: over two episode ends; entries beyond [-1, 1] exercise the clipping.
    actions = rng.uniform(-1.3, 1.3, (70, 3 + 12)).tolist()
    (tmp_path / "a.csv").write_text("\n".join(",".join(repr(v) for v in a) for a in actions) + "\n")
    (tmp_path / "s.json").write_text(json.dumps(SCENARIO))
    text = run_trace(["--env", "uav-irs", "--config", str(tmp_path / "s.json"), "--actions", str(tmp_path / "a.csv"), "--seed", str(seed), "--steps", "70"])
    rust = [json.loads(line) for line in text.splitlines()]
    py = python_trace(airis.UavIrsEnv(SCENARIO), actions, seed)
    assert len(rust) == len(py) == 70 + 1 + 2
    for r, p in zip(rust, py):
        assert r["t"] == p["t"] and r["obs"] == p["obs"]
        if "reward" in r:
            assert r["reward"] == p["reward"]
            assert (r["terminated"], r["truncated"]) == (p["terminated"], p["truncated"])
        ri, pi = r["info"], p["info"]
        assert ri["rates_mbps"] == pi["rates_mbps"].tolist()
        assert ri["user_los"] == pi["user_los"].tolist()
        assert ri["uav_m"] == pi["uav_m"].tolist() and ri["users_m"] == pi["users_m"].tolist()
        for key in ["energy_j", "fairness", "rate_term", "speed_m_s", "violation", "source_los", "full_move"]:
            assert ri[key] == pi[key], key


def test_pendulum_trajectory_equals_the_rust_trace(tmp_path):
    rng = np.random.default_rng(5)
    actions = rng.uniform(-2.5, 2.5, (230, 1)).tolist()
    (tmp_path / "a.json").write_text(json.dumps(actions))
    text = run_trace(["--env", "pendulum", "--actions", str(tmp_path / "a.json"), "--seed", "4", "--steps", "230"])
    rust = [json.loads(line) for line in text.splitlines()]
    py = python_trace(airis.PendulumEnv(), actions, 4)
    assert len(rust) == len(py)
    for r, p in zip(rust, py):
        assert r["obs"] == p["obs"] and r.get("reward") == p.get("reward")
