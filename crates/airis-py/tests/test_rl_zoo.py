"""The rl-zoo3 hyperparameter file (``airis.DATA_DIR / "rl_zoo_ppo.yml"``)."""

import subprocess
import sys

import pytest

import airis

ZOO = airis.DATA_DIR / "rl_zoo_ppo.yml"


def test_the_file_names_every_registered_id_with_airis_ppo_pc_settings():
    yaml = pytest.importorskip("yaml")
    conf = yaml.safe_load(ZOO.read_text())
    assert set(conf) == set(airis.ENV_IDS)
    for env_id, hp in conf.items():
        assert hp["policy"] == "MlpPolicy" and hp["n_envs"] == 2, env_id
        # configs/ppo_pc.toml: 2 x 600 steps, minibatch 300, 4 epochs, 2000 episodes of 300 slots.
        assert (hp["n_steps"], hp["batch_size"], hp["n_epochs"]) == (600, 300, 4)
        assert hp["n_timesteps"] == 2000 * 300 and hp["learning_rate"] == "lin_3e-4"


def test_rl_zoo_trains_an_airis_id_from_the_file(tmp_path):
    pytest.importorskip("rl_zoo3")
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", "airis/UavIrs-v0", "--gym-packages", "airis",
           "--conf-file", str(ZOO), "-n", "1200", "--seed", "0", "-f", str(tmp_path), "--eval-freq", "-1", "--device", "cpu"]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert list(tmp_path.glob("ppo/airis-UavIrs-v0_1/airis-UavIrs-v0.zip")), sorted(map(str, tmp_path.rglob("*")))
