"""An animation of a run's evaluation flight, from its folder, by one command::

    python -m airis.animate RUN_DIR [--out flight.gif] [--fps 10] [--every 1] [--size 512]

``RUN_DIR`` is a run folder of ``airis-run`` or a study (its ``trajectory.csv``, the
deterministic evaluation episode, and its ``scenario.toml``). Each slot becomes one
frame of the env's top-down view (:mod:`airis.render`: buildings, streets, the source,
the users, the UAV coloured by its altitude, the links green where clear and red where
blocked). The trajectory file holds positions only; the links' line of sight is traced
again through the city (:class:`airis.City`, the env's own exact index), so each frame
shows what the env saw. The frames are written as a looping GIF with Pillow (which
matplotlib brings), or as numbered PNGs with ``--frames DIR``.

The scenario's relative file paths (a district's ``.osm.pbf``, a ``buildings_file``)
are the study's, resolved against the working directory: run it from the repository
root, or give ``--scenario FILE``.
"""

from __future__ import annotations

import argparse
import csv
import pathlib
import re
import sys
from typing import List, Optional

import numpy as np

from .geometry import City
from .render import TopDown


def _scenario(run_dir: pathlib.Path, scenario: Optional[str]):
    if scenario is not None:
        return scenario
    path = run_dir / "scenario.toml"
    if not path.is_file():
        raise ValueError(f"{path}: no scenario.toml in the run folder (give --scenario FILE)")
    try:
        import tomllib
    except ImportError:  # Python < 3.11: the file itself (its relative paths beside it)
        return str(path)
    with open(path, "rb") as f:
        # As a dict, relative paths resolve against the working directory (the study's).
        return tomllib.load(f)


def read_trajectory(path: pathlib.Path) -> List[dict]:
    """The rows of a ``trajectory.csv``: ``t``, ``uav_m`` (x, y, z) and ``users_m``
    (each (x, y, 0)), in metres."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{path}: no rows")
    users = sorted(int(m.group(1)) for m in map(re.compile(r"u(\d+)_x").fullmatch, rows[0]) if m)
    out = []
    for r in rows:
        try:
            out.append({
                "t": int(r["t"]),
                "uav_m": [float(r["uav_x"]), float(r["uav_y"]), float(r["uav_z"])],
                "users_m": [[float(r[f"u{u}_x"]), float(r[f"u{u}_y"]), 0.0] for u in users],
            })
        except (KeyError, ValueError, TypeError) as e:
            raise ValueError(f"{path}: row t={r.get('t')!r}: {e}") from None
    return out


def frames(run_dir, scenario=None, every: int = 1, size_px: int = 512) -> List[np.ndarray]:
    """The animation's frames, one per ``every`` slots of the run's evaluation flight."""
    run_dir = pathlib.Path(run_dir)
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise ValueError(f"every: {every!r}: must be an integer >= 1")
    rows = read_trajectory(run_dir / "trajectory.csv")[::every]
    city = City(_scenario(run_dir, scenario))
    view = TopDown(city.geometry, city.config, size_px)
    uav = np.array([r["uav_m"] for r in rows])
    n_users = len(rows[0]["users_m"])
    users = np.array([u for r in rows for u in r["users_m"]]).reshape(-1, 3)
    source_los = city.line_of_sight(city.source_m, uav)
    user_los = city.line_of_sight(users, np.repeat(uav, n_users, axis=0)).reshape(len(rows), n_users)
    return [
        view.frame({**r, "source_los": bool(s), "user_los": u.tolist()}) for r, s, u in zip(rows, source_los, user_los)
    ]


def save_gif(images: List[np.ndarray], out, fps: float = 10.0) -> None:
    """Writes ``images`` as a looping GIF at ``fps`` frames per second."""
    try:
        from PIL import Image
    except ImportError as e:
        raise ImportError("writing a GIF needs Pillow: pip install pillow (or use --frames DIR)") from e
    first, *rest = [Image.fromarray(im) for im in images]
    first.save(out, save_all=True, append_images=rest, duration=int(round(1000 / fps)), loop=0, optimize=False)


def main(argv: Optional[List[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="python -m airis.animate", description=__doc__.split("\n\n")[0])
    p.add_argument("run_dir", help="a run folder (trajectory.csv, scenario.toml)")
    p.add_argument("--out", default=None, help="the GIF (default RUN_DIR/flight.gif)")
    p.add_argument("--frames", default=None, help="write numbered PNG frames to this folder instead")
    p.add_argument("--scenario", default=None, help="the scenario file, if not the run's scenario.toml")
    p.add_argument("--fps", type=float, default=10.0, help="frames per second (default 10)")
    p.add_argument("--every", type=int, default=1, help="one frame every N slots (default 1)")
    p.add_argument("--size", type=int, default=512, help="pixels on the longer side (default 512)")
    a = p.parse_args(argv)
    if not a.fps > 0:
        p.error(f"--fps: {a.fps}: must be > 0")
    try:
        images = frames(a.run_dir, a.scenario, a.every, a.size)
        if a.frames:
            from PIL import Image

            d = pathlib.Path(a.frames)
            d.mkdir(parents=True, exist_ok=True)
            for k, im in enumerate(images):
                Image.fromarray(im).save(d / f"frame_{k:04d}.png")
            print(f"{len(images)} frames in {d}")
        else:
            out = a.out or str(pathlib.Path(a.run_dir) / "flight.gif")
            save_gif(images, out, a.fps)
            print(f"{out}: {len(images)} frames at {a.fps:g} fps")
    except (ValueError, OSError, ImportError) as e:
        print(f"airis.animate: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
