"""A scenario's city from Python: its buildings, streets and source, and line-of-sight
queries for batches of segments (numpy in, numpy out).

:class:`City` builds the city of a scenario exactly as the env does (the same
generated boxes, ``buildings_file`` or OpenStreetMap district) and answers with the
env's own index, ``airis_geom::LineOfSight``: exact for boxes and for prisms with
holes (docs/model.md 1.4), so its answers equal ``info["user_los"]`` and
``info["source_los"]`` bit for bit. With :func:`airis.physics.rate` (``city=``) it
gives the rate with the blockage counted.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from . import _airis
from ._config import split_config

__all__ = ["City"]


class City:
    """The city of a scenario (``config`` and ``overrides`` as for
    :class:`airis.UavIrsEnv`), e.g. ``City()`` (the paper's), ``City(users=3)`` or
    ``City(airis.DATA_DIR / "helsinki.toml")``.

    Attributes: :attr:`geometry` (the buildings and streets, in metres),
    :attr:`source_m` (the source's position) and :attr:`size_m` (the area)."""

    def __init__(self, config: Any = None, **overrides: Any) -> None:
        path, users, config_json, overrides_json = split_config(config, overrides)
        self._core = _airis.EnvCore("uav_irs", path, users, config_json, overrides_json)
        self.geometry: dict = json.loads(self._core.city_json())
        """``size_m``, ``boxes`` (``{"min": [x, y, z], "max": [x, y, z]}``), ``prisms``
        (``{"outer": [[x, y], ...], "holes": [...], "base_m", "roof_m"}``), ``streets``
        (a district's street edges) and the grid's ``road_x_m``, ``road_y_m``."""
        cfg = json.loads(self._core.config_json())
        self.config: dict = cfg
        """The scenario, every field (as ``UavIrsEnv.config``)."""
        self.source_m = np.array(cfg["source_m"], dtype=np.float64)
        """The source's position (x, y, z), metres."""
        self.size_m = tuple(self.geometry["size_m"])
        """The area's (x, y) sides, metres."""

    @classmethod
    def of(cls, env) -> "City":
        """The city of an :class:`airis.UavIrsEnv` (its scenario, built again)."""
        return cls(env.unwrapped.config)

    def line_of_sight(self, a, b) -> np.ndarray:
        """Whether each segment ``a[k] -> b[k]`` clears every building: ``a`` and ``b``
        are ``(3,)`` or ``(K, 3)`` positions in metres (broadcast); the answer is a
        ``(K,)`` bool array, ``True`` where clear. NaN or a wrong shape raises
        ``ValueError`` naming the argument."""
        from .physics import _rows3

        a, b = _rows3(a, b)
        return self._core.line_of_sight(a, b)

    def __repr__(self) -> str:
        g = self.geometry
        return f"City(size_m={self.size_m}, boxes={len(g['boxes'])}, prisms={len(g['prisms'])})"
