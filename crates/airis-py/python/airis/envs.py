"""The airis envs as :class:`gymnasium.Env` classes.

Both wrap :class:`airis._airis.EnvCore`, the Rust env itself: the same seed gives
the same trajectory as the Rust ``trace`` example, bit for bit. Observations and
actions are ``float64`` Box spaces, as in Rust; ``dtype=np.float32`` gives
``float32`` spaces and observations (the env still computes in ``float64``: the
observation is rounded once on the way out, and the action widened on the way in).
"""

from __future__ import annotations

from typing import Any, Optional

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _airis
from ._config import split_config

_MAX_SEED = 2**64 - 1


def _seed_arg(seed: Optional[int]) -> Optional[int]:
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise ValueError(f"seed: {seed!r}: must be None or an integer from 0 to 2**64 - 1")
    seed = int(seed)
    if not 0 <= seed <= _MAX_SEED:
        raise ValueError(f"seed: {seed}: must be from 0 to 2**64 - 1")
    return seed


def _dtype(dtype: Any) -> np.dtype:
    """``float64`` (the default) or ``float32``; anything else is a ``ValueError``."""
    try:
        # np.dtype(None) is float64: refuse None here, not silently.
        d = None if dtype is None else np.dtype(dtype)
    except TypeError:
        d = None
    if d is None or d.type not in (np.float64, np.float32):
        raise ValueError(f"dtype: {dtype!r}: must be numpy.float64 (the default) or numpy.float32")
    return d


def _box(bounds, dtype: Any = np.float64) -> spaces.Box:
    low, high = bounds
    d = _dtype(dtype)
    return spaces.Box(low=low.astype(d), high=high.astype(d), dtype=d)


class _CoreEnv(gym.Env):
    """A Gymnasium env over one native core."""

    metadata = {"render_modes": [], "render_fps": 30}

    def __init__(self, core: "_airis.EnvCore", dtype: Any = np.float64) -> None:
        self._core = core
        self._dtype = _dtype(dtype)
        self.observation_space = _box(core.observation_bounds(), self._dtype)
        self.action_space = _box(core.action_bounds(), self._dtype)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Starts an episode: ``seed`` reseeds the env's RNG, ``None`` continues its
        stream (the first reset without a seed uses seed 0's stream, as in Rust)."""
        seed = _seed_arg(seed)
        super().reset(seed=seed)
        if options:
            raise ValueError(f"options: {sorted(options)}: this env takes no reset options")
        obs, info = self._core.reset(seed)
        return obs.astype(self._dtype, copy=False), info

    def step(self, action):
        """Applies ``action``; entries outside the box are clipped, NaN or a wrong
        length raise ``ValueError``."""
        obs, reward, terminated, truncated, info = self._core.step(np.asarray(action, dtype=np.float64))
        return obs.astype(self._dtype, copy=False), reward, terminated, truncated, info


class UavIrsEnv(_CoreEnv):
    """The UAV-IRS MDP of the EPPO paper (``airis_env::UavIrsEnv``).

    ``config``: ``None`` (the paper's single-user scenario), a path to a TOML or JSON
    scenario file, or a dict with the fields of the Rust ``UavIrsConfig``.
    Keyword ``overrides`` are merged on top (nested dicts key by key); ``users=n``
    starts from ``n`` users at the default starts. For example
    ``UavIrsEnv(users=3, phase_mode="learned", channel={"rows": 4, "cols": 4})``.

    ``dtype``: ``numpy.float64`` (the default) or ``numpy.float32``, the spaces'
    and the observations' type (SB3 and rl-zoo expect ``float32``).

    The observation is the UAV's (x, y, z) and each user's (x, y), scaled to
    [-1, 1] by the flight box (then the options ``time_in_obs``, ``obs_relative``,
    ``obs_los``, ``obs_velocity`` append their entries; docs/python.md). The action is the displacement in [-1, 1]^3 (times
    ``max_displacement_m``), followed in learned-phase mode by M phases in [-1, 1]
    (times pi). The reward is Jain's index times the sum rate over the energy, in
    Mbit/s per joule, less the out-of-box penalty. Info: ``rates_mbps`` (per user),
    ``rate_sum_mbps``, ``energy_j``, ``violation``, ``full_move``, ``speed_m_s``,
    ``fairness``, ``rate_term``, ``user_los``, ``source_los``, ``uav_m``,
    ``users_m`` and ``t``.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 10}

    def __init__(
        self, config: Any = None, render_mode: Optional[str] = None, dtype: Any = np.float64, **overrides: Any
    ) -> None:
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode: {render_mode!r}: must be None, 'rgb_array' or 'human'")
        path, users, config_json, overrides_json = split_config(config, overrides)
        super().__init__(_airis.EnvCore("uav_irs", path, users, config_json, overrides_json), dtype)
        self.render_mode = render_mode
        self._view = None
        self._info = None
        self._window = None

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        obs, info = super().reset(seed=seed, options=options)
        self._info = info
        if self.render_mode == "human":
            self.render()
        return obs, info

    def step(self, action):
        out = super().step(action)
        self._info = out[4]
        if self.render_mode == "human":
            self.render()
        return out

    def render(self):
        """The top-down view of the current step (:mod:`airis.render`): an (H, W, 3)
        uint8 array for ``"rgb_array"``; for ``"human"``, shown in a matplotlib window
        (and ``None`` returned). ``None`` without a render mode, or before a reset."""
        if self.render_mode is None or self._info is None:
            return None
        if self._view is None:
            from .render import TopDown

            self._view = TopDown(self.city, self.config)
        frame = self._view.frame(self._info)
        if self.render_mode == "rgb_array":
            return frame
        try:
            import matplotlib.pyplot as plt
        except ImportError as e:
            raise ImportError(
                "render_mode='human' shows the frames in a matplotlib window: pip install matplotlib "
                "(or airis[render]); 'rgb_array' needs only numpy"
            ) from e

        if self._window is None:
            plt.ion()
            fig, ax = plt.subplots(figsize=(6, 6))
            ax.set_axis_off()
            self._window = (fig, ax.imshow(frame))
        else:
            self._window[1].set_data(frame)
        self._window[0].canvas.draw_idle()
        plt.pause(1.0 / self.metadata["render_fps"])
        return None

    def close(self):
        if self._window is not None:
            import matplotlib.pyplot as plt

            plt.close(self._window[0])
            self._window = None
        super().close()

    def __getstate__(self):
        # A copy draws its own view (and window) when it first renders.
        d = dict(self.__dict__)
        d["_view"], d["_window"] = None, None
        return d

    def line_of_sight(self, a, b) -> np.ndarray:
        """Whether each segment ``a[k] -> b[k]`` (``(3,)`` or ``(K, 3)`` positions in
        metres, broadcast) clears the city's buildings: a ``(K,)`` bool array, ``True``
        where clear. The env's own exact index (``airis_geom::LineOfSight``), so it
        agrees with ``info["user_los"]`` and ``info["source_los"]`` bit for bit."""
        from .physics import _rows3

        a, b = _rows3(a, b)
        return self._core.line_of_sight(a, b)

    @property
    def config(self) -> dict:
        """The scenario, every field (the defaults included), as a dict with the
        fields of the Rust ``UavIrsConfig``: ``UavIrsEnv(env.config)`` is the same
        scenario."""
        import json

        return json.loads(self._core.config_json())

    @property
    def city(self) -> dict:
        """The city's geometry, in metres: ``size_m`` (the area), ``boxes`` (each
        ``{"min": [x, y, z], "max": [x, y, z]}``), ``prisms`` (a real district's
        buildings, each ``{"outer": [[x, y], ...], "holes": [...], "base_m", "roof_m"}``),
        ``streets`` (a real district's street edges, ``[[x0, y0], [x1, y1]]``) and the
        street grid's ``road_x_m``, ``road_y_m`` (empty in a real district)."""
        import json

        return json.loads(self._core.city_json())


class PendulumEnv(_CoreEnv):
    """airis's port of Gymnasium's Pendulum-v1 (``airis_env::Pendulum``), to check the
    binding against Gymnasium's own. Its state can be set, as Gymnasium's
    ``env.unwrapped.state``, through :attr:`state`."""

    def __init__(self, render_mode: Optional[str] = None) -> None:
        if render_mode is not None:
            raise ValueError(f"render_mode: {render_mode!r}: this env does not render")
        super().__init__(_airis.EnvCore("pendulum"))

    @property
    def state(self) -> np.ndarray:
        """``(theta, theta_dot)`` in rad and rad/s."""
        return np.array(self._core.pendulum_state())

    @state.setter
    def state(self, value) -> None:
        theta, theta_dot = (float(v) for v in value)
        self._core.set_pendulum_state(theta, theta_dot)
