"""``python -m airis.animate``: a run's evaluation flight as frames and a GIF."""

import numpy as np
import pytest

import airis
from airis import animate
from airis.render import TopDown
from conftest import REPO

RUN = REPO / "results" / "single_user" / "ppo_pc__single_user__s1"


def test_frames_follow_the_trajectory_with_the_line_of_sight_traced_again(monkeypatch):
    monkeypatch.chdir(REPO)
    rows = animate.read_trajectory(RUN / "trajectory.csv")
    assert len(rows) == 301 and rows[0]["t"] == 0 and len(rows[0]["users_m"]) == 1
    images = animate.frames(RUN, every=50)
    assert len(images) == 7 and images[0].shape[2] == 3 and images[0].dtype == np.uint8
    # Frame k is the env's top-down view of slot 50 k, its links traced through the city.
    city = airis.City(animate._scenario(RUN, None))
    r = rows[100]
    info = {**r, "source_los": bool(city.line_of_sight(city.source_m, r["uav_m"])[0]),
            "user_los": city.line_of_sight(r["users_m"], r["uav_m"]).tolist()}
    assert np.array_equal(images[2], TopDown(city.geometry, city.config).frame(info))
    assert not np.array_equal(images[0], images[-1])


def test_one_command_writes_a_looping_gif(tmp_path, monkeypatch):
    pil = pytest.importorskip("PIL.Image")
    monkeypatch.chdir(REPO)
    out = tmp_path / "flight.gif"
    assert animate.main([str(RUN), "--out", str(out), "--every", "10", "--size", "200"]) == 0
    gif = pil.open(out)
    assert gif.n_frames == 31 and max(gif.size) == 200
    assert animate.main([str(RUN), "--frames", str(tmp_path / "png"), "--every", "100"]) == 0
    assert len(list((tmp_path / "png").glob("frame_*.png"))) == 4


def test_bad_input_is_named_and_exits_2(tmp_path, capsys):
    assert animate.main([str(tmp_path)]) == 2
    assert "trajectory.csv" in capsys.readouterr().err
    with pytest.raises(ValueError, match="every"):
        animate.frames(RUN, every=0)
    (tmp_path / "trajectory.csv").write_text("t,uav_x,uav_y,uav_z,u0_x,u0_y\n0,1,2,x,4,5\n")
    with pytest.raises(ValueError, match="t='0'"):
        animate.read_trajectory(tmp_path / "trajectory.csv")
