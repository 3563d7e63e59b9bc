"""airis for Python: the UAV-IRS mmWave envs of the EPPO paper, in Rust.

- :class:`UavIrsEnv`, :class:`PendulumEnv`: ``gymnasium.Env`` classes.
- :class:`UavIrsVectorEnv`, :class:`PendulumVectorEnv`: native
  ``gymnasium.vector.VectorEnv`` classes that step N copies in Rust.
- :mod:`airis.physics`: the channel and energy models on numpy arrays.
- :class:`City`: a scenario's buildings and batched line-of-sight queries
  (:mod:`airis.geometry`).
- :mod:`airis.sb3`: :class:`airis.sb3.VecEnv`, Stable-Baselines3's ``VecEnv`` over
  the native vector env (imported on demand: it needs SB3).
- :class:`DiscretePhases`: learned phases on a b-bit surface as a ``MultiDiscrete``
  action (:mod:`airis.discrete`).

Registered on import (``gymnasium.make`` and ``gymnasium.make_vec``):

- ``airis/UavIrs-v0``: one user, phase control (the paper's EPPO setting);
- ``airis/UavIrsMulti-v0``: three users, phase control;
- ``airis/UavIrsLearned-v0``: one user, learned phases (action 3 + M);
- ``airis/UavIrsHelsinki-v0``, ``airis/UavIrsHelsinkiMulti-v0``: a real district,
  central Helsinki from OpenStreetMap (© OpenStreetMap contributors, ODbL 1.0), with
  1 and 5 users on its streets;
- ``airis/Pendulum-v1``: airis's port of Pendulum-v1.

Keyword arguments of ``gymnasium.make`` go to the env as config overrides, e.g.
``gymnasium.make("airis/UavIrs-v0", horizon=100)``.
"""

from __future__ import annotations

import pathlib as _pathlib

import gymnasium as _gym

from . import physics
from ._airis import __version__
from .discrete import DiscretePhases
from .envs import PendulumEnv, UavIrsEnv
from .geometry import City
from .vector import PendulumVectorEnv, UavIrsVectorEnv

__all__ = [
    "UavIrsEnv",
    "PendulumEnv",
    "UavIrsVectorEnv",
    "PendulumVectorEnv",
    "DiscretePhases",
    "City",
    "physics",
    "__version__",
    "ENV_IDS",
    "DATA_DIR",
]

#: The package's data: the real district of the Helsinki ids (OpenStreetMap,
#: (c) OpenStreetMap contributors, ODbL 1.0; ``data/NOTICE.md``) and its scenarios.
DATA_DIR = _pathlib.Path(__file__).parent / "data"

#: The ids registered on import, with the env keyword arguments they stand for.
ENV_IDS = {
    "airis/UavIrs-v0": {},
    "airis/UavIrsMulti-v0": {"users": 3},
    "airis/UavIrsLearned-v0": {"phase_mode": "learned"},
    # A real district: central Helsinki from OpenStreetMap, 1 and 5 users
    # (docs/model.md 1.5; configs/scenarios/helsinki*.toml).
    "airis/UavIrsHelsinki-v0": {"config": str(DATA_DIR / "helsinki.toml")},
    "airis/UavIrsHelsinkiMulti-v0": {"config": str(DATA_DIR / "helsinki_five_users.toml")},
}


def _register() -> None:
    # Every registered scenario keeps the default horizon (300 slots): the spec says so
    # (``max_episode_steps``), and the env truncates there itself. A ``horizon`` passed
    # to ``gymnasium.make`` above it needs ``max_episode_steps`` raised with it.
    horizon = int(physics.default_scenario()["horizon"])
    for env_id, kwargs in ENV_IDS.items():
        if env_id not in _gym.registry:
            _gym.register(
                id=env_id,
                entry_point="airis.envs:UavIrsEnv",
                vector_entry_point="airis.vector:UavIrsVectorEnv",
                kwargs=dict(kwargs),
                max_episode_steps=horizon,
            )
    if "airis/Pendulum-v1" not in _gym.registry:
        _gym.register(
            id="airis/Pendulum-v1",
            entry_point="airis.envs:PendulumEnv",
            vector_entry_point="airis.vector:PendulumVectorEnv",
            max_episode_steps=200,
        )


_register()
