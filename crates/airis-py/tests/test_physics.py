"""The channel and energy models on numpy arrays, against numpy re-derivations."""

import numpy as np
import pytest

import airis
from airis import physics

SU, UAV, USER = np.array([-200.0, 0.0, 25.0]), np.array([305.0, 205.0, 100.0]), np.array([305.0, 205.0, 0.0])
LOS_ONLY = {"fading": {"model": "los_only"}}


def steering_numpy(u, rows=10, cols=10, spacing=0.5):
    u = u / np.linalg.norm(u)
    m_r, m_c = np.divmod(np.arange(rows * cols), cols)
    return np.exp(1j * 2 * np.pi * spacing * (m_c * u[1] + m_r * u[2]))


def test_steering_vectors_match_the_formula():
    dirs = np.random.default_rng(0).normal(size=(6, 3))
    a = physics.steering_vectors(dirs)
    assert a.shape == (6, 100) and a.dtype == np.complex128
    for k in range(6):
        assert np.allclose(a[k], steering_numpy(dirs[k]), atol=1e-12)
    assert np.allclose(physics.steering_vectors([1.0, 0.0, 0.0]), 1.0)  # broadside


def test_rate_at_the_papers_geometry():
    r = physics.rate(SU, UAV, USER, channel=LOS_ONLY)
    assert r.shape == (1,)
    assert abs(r[0] / 1e6 - 18.9) < 0.3  # the Rust crate doc example


def test_geometric_phases_align_the_los_cascade():
    g = physics.links(UAV, SU, channel=LOS_ONLY)
    h = physics.links(UAV, USER, channel=LOS_ONLY)
    phases = physics.phase_control(SU, UAV, USER, channel=LOS_ONLY)
    c = physics.cascaded_gain(g, phases, h)
    # Coherent sum: |c| is the sum of the element amplitudes.
    assert abs(abs(c[0]) - np.sum(np.abs(g[0]) * np.abs(h[0]))) < 1e-9 * abs(c[0])
    assert abs(c[0]) > 50 * abs(physics.cascaded_gain(g, np.zeros((1, 100)), h)[0])


def test_rate_equals_the_shannon_formula_from_the_gain():
    users = np.stack([USER + [dx, 0.0, 0.0] for dx in [0.0, 50.0, 120.0, 300.0]])
    phases = physics.phase_control(SU, UAV, users, channel=LOS_ONLY)
    g = physics.links(UAV, SU, channel=LOS_ONLY)
    h = physics.links(UAV, users, channel=LOS_ONLY)
    c = physics.cascaded_gain(np.repeat(g, 4, axis=0), phases, h)
    d = physics.default_scenario()["channel"]
    noise_w = 10 ** (d["noise_psd_dbm_hz"] / 10) * 1e-3 * d["bandwidth_hz"]
    expected = d["bandwidth_hz"] * np.log2(1 + d["tx_power_w"] * np.abs(c) ** 2 / noise_w)
    got = physics.rate(SU, UAV, users, phases=phases, channel=LOS_ONLY)
    assert np.allclose(got, expected, rtol=1e-12)
    assert np.all(np.diff(got) < 0)  # farther users, lower rates


def test_blocked_hop_has_no_link():
    assert np.all(physics.links(UAV, USER, los=False) == 0)


def test_fading_is_seeded():
    a = physics.links(UAV, USER, seed=3)
    assert np.array_equal(a, physics.links(UAV, USER, seed=3))
    assert not np.array_equal(a, physics.links(UAV, USER, seed=4))


def test_propulsion_power_curve():
    v = np.linspace(0.0, 30.0, 301)
    p = physics.propulsion_power(v)
    assert p.shape == v.shape
    assert abs(p[0] - 288.06) < 0.01  # hover, as the env's doc example
    i = int(np.argmin(p))
    assert 8.0 < v[i] < 12.0 and 245.0 < p[i] < 250.0  # the speed of least power, about 248 W
    climb = physics.propulsion_power(0.0, 2.0)
    assert climb > p[0]
    assert physics.propulsion_power([[1.0, 2.0]], 0.0).shape == (1, 2)


def test_bad_physics_inputs_raise():
    with pytest.raises(ValueError, match="non-zero"):
        physics.steering_vectors([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="directions"):
        physics.steering_vectors(np.zeros((2, 4)))
    with pytest.raises(ValueError, match="rows"):
        physics.steering_vectors([1.0, 0, 0], channel={"rows": 0})
    with pytest.raises(ValueError, match="channel"):
        physics.rate(SU, UAV, USER, channel={"carrier_ghz": 28})
    with pytest.raises(ValueError, match="mode"):
        physics.phase_control(SU, UAV, USER, mode="magic")
    with pytest.raises(ValueError, match="phases"):
        physics.rate(SU, UAV, USER, phases=np.zeros((1, 7)))
    with pytest.raises(ValueError, match="finite"):
        physics.rate(SU, [np.nan, 0.0, 100.0], USER)
    with pytest.raises(ValueError, match="v_h"):
        physics.propulsion_power(-1.0)
    with pytest.raises(ValueError, match="coincides"):
        physics.links(UAV, UAV)
