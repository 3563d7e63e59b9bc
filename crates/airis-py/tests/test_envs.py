"""The Gymnasium envs: the checker, determinism, configs and infos."""

import json
import warnings

import gymnasium as gym
import numpy as np
import pytest

import airis
from conftest import check_env

IDS = ["airis/UavIrs-v0", "airis/UavIrsMulti-v0", "airis/UavIrsLearned-v0", "airis/Pendulum-v1"]


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes(env_id):
    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # Gymnasium's own advice for Pendulum's [-2, 2] torque box, not an error.
        warnings.filterwarnings("ignore", message=".*symmetric and normalized space")
        check_env(env.unwrapped)


def test_registered_shapes():
    m = 100
    shapes = {
        "airis/UavIrs-v0": ((5,), (3,)),
        "airis/UavIrsMulti-v0": ((3 + 2 * 3,), (3,)),
        "airis/UavIrsLearned-v0": ((5,), (3 + m,)),
        "airis/Pendulum-v1": ((3,), (1,)),
    }
    for env_id, (obs, act) in shapes.items():
        env = gym.make(env_id)
        assert env.observation_space.shape == obs
        assert env.action_space.shape == act
        assert env.observation_space.dtype == np.float64


def rollout(env, seed, steps, action_seed):
    rng = np.random.default_rng(action_seed)
    obs, _ = env.reset(seed=seed)
    out = [obs.copy()]
    for _ in range(steps):
        a = rng.uniform(-1.0, 1.0, env.action_space.shape)
        obs, r, term, trunc, info = env.step(a)
        out.append(np.concatenate([obs, [r, info["energy_j"], info["rate_sum_mbps"]]]))
        if term or trunc:
            obs, _ = env.reset()
            out.append(obs.copy())
    return out


def test_same_seed_same_trajectory():
    a = rollout(airis.UavIrsEnv(users=2, horizon=40), 7, 100, 1)
    b = rollout(airis.UavIrsEnv(users=2, horizon=40), 7, 100, 1)
    c = rollout(airis.UavIrsEnv(users=2, horizon=40), 8, 100, 1)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not all(np.array_equal(x, y) for x, y in zip(a, c))


def test_step_returns_gymnasium_tuples_and_info():
    env = gym.make("airis/UavIrsMulti-v0")
    obs, info = env.reset(seed=3)
    assert obs.shape == (9,) and info["t"] == 0
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert isinstance(reward, float) and isinstance(terminated, bool) and isinstance(truncated, bool)
    for key in ["rates_mbps", "user_los"]:
        assert info[key].shape == (3,)
    assert info["users_m"].shape == (3, 3) and info["uav_m"].shape == (3,)
    for key in ["energy_j", "fairness", "rate_term", "speed_m_s", "rate_sum_mbps"]:
        assert np.isfinite(info[key])
    assert isinstance(info["violation"], bool) and isinstance(info["source_los"], bool)
    assert info["rate_sum_mbps"] == pytest.approx(info["rates_mbps"].sum())


def test_hover_energy_matches_rust_doc_example():
    env = airis.UavIrsEnv()
    env.reset(seed=0)
    _, _, _, _, info = env.step([0.0, 0.0, 0.0])
    assert abs(info["energy_j"] - 288.06) < 1e-9


def test_truncates_at_the_horizon():
    env = airis.UavIrsEnv(horizon=5)
    env.reset(seed=0)
    flags = [env.step(np.zeros(3))[3] for _ in range(5)]
    assert flags == [False, False, False, False, True]


def test_config_from_dict_toml_and_json_files(tmp_path):
    cfg = {"horizon": 25, "channel": {"rows": 4, "cols": 4}, "phase_mode": "learned"}
    from_dict = airis.UavIrsEnv(cfg)
    (tmp_path / "s.json").write_text(json.dumps(cfg))
    (tmp_path / "s.toml").write_text('horizon = 25\nphase_mode = "learned"\n[channel]\nrows = 4\ncols = 4\n')
    for env in [from_dict, airis.UavIrsEnv(tmp_path / "s.json"), airis.UavIrsEnv(str(tmp_path / "s.toml"))]:
        assert env.action_space.shape == (3 + 16,)
        assert env.config["horizon"] == 25
        # Nested tables merge: the other channel fields keep their defaults.
        assert env.config["channel"]["carrier_hz"] == 28e9
    over = airis.UavIrsEnv(cfg, horizon=9)
    assert over.config["horizon"] == 9 and over.config["channel"]["rows"] == 4


def test_default_scenario_round_trips():
    d = airis.physics.default_scenario()
    assert d["horizon"] == 300 and d["channel"]["rows"] == 10
    assert airis.UavIrsEnv(d).config == d


def test_make_passes_overrides():
    env = gym.make("airis/UavIrs-v0", horizon=12, users=2)
    assert env.unwrapped.config["horizon"] == 12
    assert env.observation_space.shape == (7,)


UMI = {"pathloss": {"model": "umi_street_canyon"}}


def test_a_tagged_model_switched_from_a_dict_starts_from_its_own_defaults():
    # The default path loss is log-distance: naming UMi must replace the variant,
    # not merge log-distance's `exponent` into it.
    env = airis.UavIrsEnv(channel=UMI)
    assert env.config["channel"]["pathloss"] == {"model": "umi_street_canyon", "ut_height_m": 1.5, "min_distance_m": 10.0}
    assert airis.UavIrsEnv({"channel": UMI}).config["channel"]["pathloss"]["model"] == "umi_street_canyon"
    env = gym.make("airis/UavIrs-v0", channel=UMI)
    assert env.unwrapped.config["channel"]["pathloss"]["model"] == "umi_street_canyon"
    env.reset(seed=0)
    env.step(np.zeros(3))
    # The same variant still merges key by key.
    env = airis.UavIrsEnv(channel={"pathloss": {"model": "log_distance", "exponent": 3.0}})
    assert env.config["channel"]["pathloss"] == {"model": "log_distance", "ref_db": 30.0, "ref_distance_m": 1.0, "exponent": 3.0}
    g = airis.physics.links(np.array([300.0, 200.0, 100.0]), np.array([[300.0, 200.0, 0.0]]), channel=UMI)
    assert np.all(np.isfinite(g))


def test_users_that_conflict_with_a_config_file_or_dict_raise(tmp_path):
    path = tmp_path / "one.toml"
    path.write_text("horizon = 30\n")
    # The multi-user id passes users=3; the file has one user: a conflict, not a silent pick.
    with pytest.raises(ValueError, match="users=3.*conflicts with the config file"):
        gym.make("airis/UavIrsMulti-v0", config=str(path))
    with pytest.raises(ValueError, match="users=2.*conflicts"):
        airis.UavIrsEnv({"users_m": [[305.0, 205.0]]}, users=2)
    # Agreeing users are fine, and the single-user id takes a file as it is.
    assert len(airis.UavIrsEnv(str(path), users=1).config["users_m"]) == 1
    assert len(gym.make("airis/UavIrs-v0", config=str(path)).unwrapped.config["users_m"]) == 1


def test_the_helsinki_ids_fly_a_real_district_with_its_buildings_and_streets():
    import pathlib
    tomllib = pytest.importorskip("tomllib")

    env = gym.make("airis/UavIrsHelsinkiMulti-v0")
    obs, info = env.reset(seed=3)
    city = env.unwrapped.city
    assert len(city["prisms"]) == 152 and not city["boxes"]
    assert any(p.get("holes") for p in city["prisms"]), "courtyards are kept"
    assert len(city["streets"]) > 1000 and not city["road_x_m"]
    w, h = city["size_m"]
    assert 777 < w < 778 and 779 < h < 781
    blocked = 0
    for _ in range(300):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert np.isfinite(reward) and env.observation_space.contains(obs)
        blocked += sum(not l for l in info["user_los"])
        if terminated or truncated:
            break
    assert 0 < blocked < 5 * 300
    # The packaged scenarios are configs/scenarios/' own, less the district file's path.
    root = pathlib.Path(__file__).resolve().parents[3] / "configs" / "scenarios"
    for name in ["helsinki.toml", "helsinki_five_users.toml"]:
        packaged = tomllib.loads((airis.DATA_DIR / name).read_text())
        repo = tomllib.loads((root / name).read_text())
        packaged["city"]["osm"].pop("file")
        repo["city"]["osm"].pop("file")
        assert packaged == repo, name


def test_every_registered_id_states_its_episode_length():
    for env_id in list(airis.ENV_IDS) + ["airis/Pendulum-v1"]:
        spec = gym.spec(env_id)
        env = gym.make(env_id)
        want = env.unwrapped.config["horizon"] if env_id != "airis/Pendulum-v1" else 200
        assert spec.max_episode_steps == want, env_id
        env.reset(seed=0)
        steps, done = 0, False
        while not done:
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            steps, done = steps + 1, terminated or truncated
        assert steps == want, env_id


@pytest.mark.parametrize("env_id", ["airis/UavIrs-v0", "airis/UavIrsHelsinkiMulti-v0", "airis/Pendulum-v1"])
def test_envs_pickle_and_deepcopy_and_continue_exactly(env_id):
    import copy
    import pickle

    env = gym.make(env_id)
    env.reset(seed=5)
    rng = np.random.default_rng(0)
    low, high = env.action_space.low, env.action_space.high
    acts = [rng.uniform(low, high) for _ in range(60)]
    for a in acts[:20]:
        env.step(a)
    twins = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
    for a in acts[20:]:
        want = env.step(a)
        for twin in twins:
            got = twin.step(a)
            assert np.array_equal(got[0], want[0]) and got[1] == want[1] and got[2:4] == want[2:4], env_id
    # A reset continues each copy's own stream alike.
    want = env.reset()[0]
    for twin in twins:
        assert np.array_equal(twin.reset()[0], want)


def test_async_vector_env_runs_the_envs_in_spawned_processes():
    # "spawn" pickles the env makers and builds the envs in fresh interpreters, which
    # have not imported airis: the "module:id" form makes Gymnasium import it first.
    fns = [lambda: gym.make("airis:airis/UavIrs-v0") for _ in range(2)]
    asy = gym.vector.AsyncVectorEnv(fns, context="spawn")
    syn = gym.vector.SyncVectorEnv(fns)
    try:
        assert np.array_equal(asy.reset(seed=3)[0], syn.reset(seed=3)[0])
        rng = np.random.default_rng(1)
        for _ in range(20):
            a = rng.uniform(-1, 1, size=(2, 3))
            x, y = asy.step(a), syn.step(a)
            assert np.array_equal(x[0], y[0]) and np.array_equal(x[1], y[1])
    finally:
        asy.close()
        syn.close()


def test_sb3_subproc_vec_env_when_sb3_is_installed():
    vec_env = pytest.importorskip("stable_baselines3.common.vec_env")
    venv = vec_env.SubprocVecEnv([lambda: gym.make("airis:airis/UavIrs-v0") for _ in range(2)], start_method="spawn")
    try:
        obs = venv.reset()
        assert obs.shape == (2, 5)
        obs, rewards, dones, infos = venv.step(np.zeros((2, 3)))
        assert np.isfinite(rewards).all()
    finally:
        venv.close()


def test_render_rgb_array_draws_the_city_the_links_and_the_uav():
    for env_id in ["airis/UavIrs-v0", "airis/UavIrsHelsinkiMulti-v0"]:
        env = gym.make(env_id, render_mode="rgb_array")
        assert "rgb_array" in env.metadata["render_modes"]
        _, info = env.reset(seed=1)
        frame = env.render()
        assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
        view = env.unwrapped._view
        # A building's interior is grey, the UAV's disc is drawn where the UAV is.
        grey = (frame[..., 0] == frame[..., 1]) & (frame[..., 1] == frame[..., 2]) & (frame[..., 0] < 220) & (frame[..., 0] > 40)
        assert grey.mean() > 0.05, env_id
        x, y = (int(v) for v in view.px(info["uav_m"]))
        r, g, b = frame[y, x]
        assert g == 60 and r + b >= 254, (env_id, frame[y, x])
        # Each link is drawn green (clear) or red (blocked).
        green = (frame == [40, 160, 60]).all(axis=-1).sum()
        red = (frame == [215, 40, 40]).all(axis=-1).sum()
        assert green + red > 20
        env.step(np.array([1.0, 0.0, 0.0]))  # a full move east: the disc moves
        assert not np.array_equal(env.render(), frame)
        env.close()
    # SB3's make_vec_env passes render_mode="rgb_array": it must be accepted.
    assert airis.UavIrsEnv(render_mode="rgb_array").render() is None  # before a reset
    with pytest.raises(ValueError, match="render_mode"):
        airis.UavIrsEnv(render_mode="ansi")


@pytest.mark.parametrize("env_id", ["airis/UavIrs-v0", "airis/UavIrsHelsinki-v0"])
def test_float32_spaces_and_observations_pass_the_checker_and_equal_the_rounded_float64(env_id):
    env64, env32 = gym.make(env_id), gym.make(env_id, dtype=np.float32)
    assert env32.observation_space.dtype == np.float32 and env32.action_space.dtype == np.float32
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env32.unwrapped)
    o64, _ = env64.reset(seed=3)
    o32, _ = env32.reset(seed=3)
    assert o32.dtype == np.float32 and np.array_equal(o32, o64.astype(np.float32))
    rng = np.random.default_rng(0)
    for _ in range(40):
        a = rng.uniform(-1, 1, 3)
        s64, s32 = env64.step(a), env32.step(a.astype(np.float32))
        assert s32[0].dtype == np.float32 and s32[0] in env32.observation_space
        assert s64[0].dtype == np.float64 and np.isfinite(s32[1])
    # Same float32 actions, same trajectory: only the observation's rounding differs.
    e64, e32 = airis.UavIrsEnv(), airis.UavIrsEnv(dtype=np.float32)
    e64.reset(seed=1), e32.reset(seed=1)
    for _ in range(20):
        a = rng.uniform(-1, 1, 3).astype(np.float32)
        x, y = e64.step(a), e32.step(a)
        assert np.array_equal(y[0], x[0].astype(np.float32)) and x[1] == y[1]
    venv = airis.UavIrsVectorEnv(3, dtype=np.float32)
    assert venv.single_observation_space.dtype == np.float32
    obs, _ = venv.reset(seed=0)
    assert obs.dtype == np.float32
    obs, *_ = venv.step(np.zeros((3, 3), dtype=np.float32))
    assert obs.dtype == np.float32
    for bad in ["float16", np.int64, "bogus", None]:
        with pytest.raises(ValueError, match="dtype"):
            airis.UavIrsEnv(dtype=bad)


def test_config_gives_every_field_with_its_default_and_builds_the_same_scenario():
    c = airis.UavIrsEnv().config
    # The fields that Rust's serde leaves out at their defaults are all there.
    for key, default in [("obs_relative", False), ("obs_los", False), ("obs_velocity", False),
                         ("action_mode", "displacement"), ("fading_stream", "keyed"), ("time_in_obs", False)]:
        assert c[key] == default, key
    assert c["city"]["source"] == "generated" and c["city"]["osm"] is None
    assert c["channel"]["irs"] == {"bits": 0, "reflection": {"model": "ideal"}, "csi_error_variance": 0.0, "amplitude_aware": False}
    assert airis.physics.default_scenario() == c
    for env in [airis.UavIrsEnv(obs_los=True, action_mode="velocity", channel={"irs": {"bits": 2}}),
                gym.make("airis/UavIrsHelsinki-v0").unwrapped]:
        again = airis.UavIrsEnv(env.config)
        assert again.config == env.config
        assert again.observation_space == env.observation_space
    assert airis.UavIrsEnv(obs_los=True).config["obs_los"] is True
