"""The IRS as built from Python: quantised phases, the practical amplitude and CSI
error in ``airis.physics``, replayed in numpy from the Rust trace."""

import json

import numpy as np
import pytest

from airis import physics
from conftest import run_trace

SU, UAV, USER = np.array([-200.0, 0.0, 25.0]), np.array([305.0, 205.0, 100.0]), np.array([300.0, 190.0, 0.0])
PRACTICAL = {"model": "practical", "beta_min": 0.2, "phi_rad": 0.43 * np.pi, "alpha": 1.6}


def beta_numpy(w, beta_min=0.2, phi=0.43 * np.pi, alpha=1.6):
    """Abeywickrama et al. 2020, Eq. 5, re-derived."""
    return (1 - beta_min) * ((np.sin(w - phi) + 1) / 2) ** alpha + beta_min


def channel(**irs):
    return {"fading": {"model": "los_only"}, "irs": irs}


@pytest.mark.parametrize("bits", [1, 2, 3])
def test_quantised_phases_lie_on_the_levels_and_lose_about_sinc_squared(bits):
    ideal = physics.rate(SU, UAV, USER, channel=channel())
    phases = physics.phase_control(SU, UAV, USER, channel=channel(bits=bits))
    step = 2 * np.pi / 2**bits
    assert np.allclose(phases / step, np.round(phases / step), atol=1e-9)
    assert phases.min() >= -np.pi and phases.max() < np.pi
    quantised = physics.rate(SU, UAV, USER, channel=channel(bits=bits))
    # The received power, from the rate, against the asymptotic sinc^2 (M = 100).
    b, noise = 2e6, 10 ** (-174 / 10) * 1e-3 * 2e6
    snr = lambda r: (2 ** (r / b) - 1)  # noqa: E731
    loss = snr(quantised[0]) / snr(ideal[0])
    x = np.pi / 2**bits
    assert abs(loss - (np.sin(x) / x) ** 2) < 0.05, loss
    assert noise > 0


def test_the_reflection_diagonal_follows_the_practical_model():
    w = np.linspace(-np.pi, np.pi, 100, endpoint=False)[None, :]
    d = physics.reflection(w, channel={"irs": {"reflection": PRACTICAL}})
    assert np.allclose(d, beta_numpy(w) * np.exp(1j * w), atol=1e-14)
    assert np.allclose(physics.reflection(w), np.exp(1j * w), atol=1e-15)
    d2 = physics.reflection(w, channel={"irs": {"bits": 1, "reflection": PRACTICAL}})
    q = np.where(np.abs(np.angle(np.exp(1j * w))) < np.pi / 2, 0.0, -np.pi)
    assert np.allclose(np.angle(d2 * np.exp(-1j * q)), 0.0, atol=1e-12)


def test_rate_with_given_phases_uses_the_hardware_diagonal():
    cfg = channel(bits=2, reflection=PRACTICAL)
    g, h = physics.links(UAV, SU, channel=cfg), physics.links(UAV, USER, channel=cfg)
    phases = np.random.default_rng(0).uniform(-np.pi, np.pi, (1, 100))
    c = np.sum(g * physics.reflection(phases, channel=cfg) * h, axis=1)
    assert np.allclose(physics.cascaded_gain(g, phases, h, channel=cfg), c, rtol=1e-12)
    expected = 2e6 * np.log2(1 + 15 * np.abs(c) ** 2 / (10 ** (-174 / 10) * 1e-3 * 2e6))
    assert np.allclose(physics.rate(SU, UAV, USER, phases=phases, channel=cfg), expected, rtol=1e-12)


def test_csi_error_is_seeded_and_costs_rate_on_average():
    cfg = channel(csi_error_variance=0.5)
    perfect = physics.rate(SU, UAV, USER, mode="csi_optimal", channel=channel())[0]
    rates = [physics.rate(SU, UAV, USER, mode="csi_optimal", channel=cfg, seed=s)[0] for s in range(40)]
    assert rates[3] == physics.rate(SU, UAV, USER, mode="csi_optimal", channel=cfg, seed=3)[0]
    assert len(set(rates)) == 40 and max(rates) < perfect
    zero = physics.rate(SU, UAV, USER, mode="csi_optimal", channel=channel(csi_error_variance=0.0))[0]
    assert zero == perfect


def test_bad_hardware_fields_raise_naming_them():
    for irs, field in [({"bits": 9}, "irs.bits"), ({"csi_error_variance": -1.0}, "irs.csi_error_variance"),
                       ({"reflection": {"model": "practical", "beta_min": 2.0}}, "irs.reflection.beta_min")]:
        with pytest.raises(ValueError, match=field.replace(".", r"\.")):
            physics.rate(SU, UAV, USER, channel={"irs": irs})


def test_the_trace_replays_in_numpy_on_built_hardware(tmp_path):
    """Every rate of a traced episode on a 2-bit practical surface with CSI error,
    recomputed in numpy from the trace's positions and phases (LoS-only hops)."""
    scenario = {"horizon": 40, "city": {"buildings_per_block": 0},
                "channel": {"rows": 4, "cols": 4, "fading": {"model": "los_only"},
                            "irs": {"bits": 2, "reflection": PRACTICAL, "csi_error_variance": 0.3}}}
    (tmp_path / "s.json").write_text(json.dumps(scenario))
    text = run_trace(["--env", "uav-irs", "--config", str(tmp_path / "s.json"), "--policy", "random", "--seed", "2", "--steps", "40"])
    lines = [json.loads(x) for x in text.splitlines() if '"reward"' in x]
    assert len(lines) == 40
    ch = scenario["channel"]
    for line in lines:
        info = line["info"]
        uav, user = np.array(info["uav_m"]), np.array(info["users_m"][0])
        w = np.array(info["phases"][0])
        step = np.pi / 2
        assert np.allclose(w / step, np.round(w / step), atol=1e-9)
        g, h = physics.links(uav, SU, channel=ch), physics.links(uav, user, channel=ch)
        c = np.sum(g[0] * beta_numpy(w) * np.exp(1j * w) * h[0])
        rate = 2e6 * np.log2(1 + 15 * abs(c) ** 2 / (10 ** (-174 / 10) * 1e-3 * 2e6)) / 1e6
        assert abs(rate - info["rates_mbps"][0]) < 1e-9 * max(rate, 1.0), (rate, info["rates_mbps"][0])


def test_discrete_phases_give_a_multidiscrete_action_that_lands_on_its_levels(tmp_path):
    import airis
    from gymnasium.utils.env_checker import check_env

    scenario = {"phase_mode": "learned", "channel": {"rows": 3, "cols": 4, "irs": {"bits": 2}}}
    env = airis.DiscretePhases(airis.UavIrsEnv(scenario))
    assert env.action_space["phases"].nvec.tolist() == [4] * 12
    check_env(env, skip_render_check=True)
    # The Box actions the wrapper sends, through the Rust trace: every phase the env
    # sets is exactly the chosen level.
    rng = np.random.default_rng(1)
    picks = [rng.integers(0, 4, 12) for _ in range(5)]
    rows = [env.action({"move": np.zeros(3), "phases": k}) for k in picks]
    (tmp_path / "a.csv").write_text("\n".join(",".join(repr(float(v)) for v in r) for r in rows) + "\n")
    (tmp_path / "s.json").write_text(json.dumps(scenario))
    text = run_trace(["--env", "uav-irs", "--config", str(tmp_path / "s.json"), "--actions", str(tmp_path / "a.csv"), "--steps", "5"])
    steps = [json.loads(x) for x in text.splitlines() if '"reward"' in x]
    for k, line in zip(picks, steps):
        want = (2 * np.pi * k / 4 + np.pi) % (2 * np.pi) - np.pi
        assert np.allclose(line["info"]["phases"][0], want, atol=1e-12), (k, line["info"]["phases"][0])
    with pytest.raises(ValueError, match="phases"):
        env.step({"move": np.zeros(3), "phases": np.full(12, 4)})
    with pytest.raises(ValueError, match="channel.irs.bits"):
        airis.DiscretePhases(airis.UavIrsEnv({"phase_mode": "learned"}))
    with pytest.raises(ValueError, match="phase_mode"):
        airis.DiscretePhases(airis.UavIrsEnv({"channel": {"irs": {"bits": 1}}}))
