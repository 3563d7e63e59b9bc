"""A native :class:`gymnasium.vector.VectorEnv`: N envs stepped in Rust.

The copies live in :class:`airis._airis.VectorCore`; one ``step`` call releases the
GIL, steps all N and writes into numpy arrays. Autoreset follows Gymnasium 1.x:
``"next_step"`` (Gymnasium's default: the step after an episode's end resets that
copy, ignoring its action, with reward 0) or ``"same_step"`` (the copy resets in
the step that ends it; ``info["final_obs"]`` holds its final observation, flagged
in ``info["_final_obs"]``). ``reset(seed=s)`` seeds copy ``i`` with ``s + i``, as
``SyncVectorEnv``, so copy ``i`` equals a single env reset with ``s + i``.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence, Union

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from . import _airis
from ._config import split_config
from .envs import _box, _dtype, _seed_arg


class _CoreVectorEnv(gym.vector.VectorEnv):
    def __init__(self, core: "_airis.VectorCore", mode: AutoresetMode, copy: bool, dtype: Any = np.float64) -> None:
        self._core = core
        self.num_envs = core.num_envs
        self._dtype = _dtype(dtype)
        self.single_observation_space = _box(core.observation_bounds(), self._dtype)
        self.single_action_space = _box(core.action_bounds(), self._dtype)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.metadata = {"autoreset_mode": mode, "render_modes": []}
        self.render_mode = None
        self.copy = copy
        n, od = self.num_envs, self.single_observation_space.shape[0]
        self._obs = np.zeros((n, od))
        self._final_obs = np.zeros((n, od))
        self._rewards = np.zeros(n)
        self._terminated = np.zeros(n, dtype=bool)
        self._truncated = np.zeros(n, dtype=bool)
        self._ended = np.zeros(n, dtype=bool)

    def _infos(self) -> dict:
        infos = self._core.infos()
        if infos:
            # Every copy has every key: one all-true mask, shared by the keys.
            mask = np.ones(self.num_envs, dtype=bool)
            infos.update({"_" + k: mask for k in list(infos)})
        return infos

    def reset(
        self,
        *,
        seed: Optional[Union[int, Sequence[Optional[int]]]] = None,
        options: Optional[dict] = None,
    ):
        """Resets every copy: ``seed`` an int (copy ``i`` gets ``seed + i``), a list of
        N seeds, or ``None`` (each copy continues its stream)."""
        if options:
            raise ValueError(f"options: {sorted(options)}: this env takes no reset options")
        if seed is None:
            seeds = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [_seed_arg(int(seed) + i) for i in range(self.num_envs)]
        else:
            seeds = [_seed_arg(s) for s in seed]
        if seed is not None and not isinstance(seed, (list, tuple)):
            self._np_random, self._np_random_seed = gym.utils.seeding.np_random(int(seed))
        self._core.reset(seeds, self._obs)
        return self._obs_out(), self._infos()

    def _out(self, a: np.ndarray) -> np.ndarray:
        return a.copy() if self.copy else a

    def _obs_out(self) -> np.ndarray:
        # float32 observations are always a new array (the envs compute in float64).
        return self._out(self._obs) if self._dtype == np.float64 else self._obs.astype(self._dtype)

    def step(self, actions):
        """Steps every copy with its row of ``actions`` (``[N, A]``)."""
        a = np.ascontiguousarray(actions, dtype=np.float64).reshape(self.num_envs, -1)
        self._core.step(
            a, self._obs, self._rewards, self._terminated, self._truncated, self._final_obs, self._ended
        )
        infos = self._infos()
        if self._ended.any():
            final = np.full(self.num_envs, None, dtype=object)
            for i in np.flatnonzero(self._ended):
                final[i] = self._final_obs[i].astype(self._dtype)
            ended = self._ended.copy()
            infos["final_obs"], infos["_final_obs"] = final, ended
            fin = self._core.final_infos()
            if fin:
                fin.update({"_" + k: ended for k in list(fin)})
            infos["final_info"], infos["_final_info"] = fin, ended
        return (
            self._obs_out(),
            self._out(self._rewards),
            self._out(self._terminated),
            self._out(self._truncated),
            infos,
        )


def _mode(autoreset_mode: Union[str, AutoresetMode]) -> AutoresetMode:
    try:
        mode = AutoresetMode(autoreset_mode) if isinstance(autoreset_mode, str) else autoreset_mode
    except ValueError:
        mode = None
    if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
        raise ValueError(
            f"autoreset_mode: {autoreset_mode!r}: must be AutoresetMode.NEXT_STEP or AutoresetMode.SAME_STEP"
        )
    return mode


def _native(mode: AutoresetMode) -> str:
    return "next_step" if mode == AutoresetMode.NEXT_STEP else "same_step"


class UavIrsVectorEnv(_CoreVectorEnv):
    """``num_envs`` copies of :class:`airis.UavIrsEnv` with one scenario (the same
    ``config`` and ``overrides``). ``copy=False`` returns the internal arrays, which
    the next step overwrites. Infos are arrays: ``rates_mbps`` and ``user_los``
    ``[N, U]``; ``energy_j``, ``violation``, ``fairness``, ``source_los``,
    ``speed_m_s``, ``rate_term`` ``[N]``; ``uav_m`` ``[N, 3]``, each with its
    ``_key`` mask. ``dtype=numpy.float32`` gives ``float32`` spaces and
    observations (always new arrays then), as :class:`airis.UavIrsEnv`."""

    def __init__(
        self,
        num_envs: int,
        config: Any = None,
        autoreset_mode: Union[str, AutoresetMode] = AutoresetMode.NEXT_STEP,
        copy: bool = True,
        max_episode_steps: Optional[int] = None,
        dtype: Any = np.float64,
        **overrides: Any,
    ) -> None:
        mode = _mode(autoreset_mode)
        path, users, config_json, overrides_json = split_config(config, overrides)
        core = _airis.VectorCore("uav_irs", _num(num_envs), path, users, config_json, overrides_json, _native(mode))
        if max_episode_steps is not None:
            # ``gymnasium.make_vec`` passes the spec's limit. The envs truncate at their
            # own horizon, so a limit below it cannot be honoured.
            from .envs import UavIrsEnv

            _same_limit(max_episode_steps, UavIrsEnv(config, **overrides).config["horizon"])
        super().__init__(core, mode, copy, dtype)


class PendulumVectorEnv(_CoreVectorEnv):
    """``num_envs`` copies of :class:`airis.PendulumEnv`."""

    def __init__(
        self,
        num_envs: int,
        autoreset_mode: Union[str, AutoresetMode] = AutoresetMode.NEXT_STEP,
        copy: bool = True,
        max_episode_steps: Optional[int] = None,
    ) -> None:
        mode = _mode(autoreset_mode)
        core = _airis.VectorCore("pendulum", _num(num_envs), autoreset=_native(mode))
        if max_episode_steps is not None:
            _same_limit(max_episode_steps, 200)
        super().__init__(core, mode, copy)


def _same_limit(max_episode_steps: Any, horizon: int) -> None:
    if isinstance(max_episode_steps, bool) or not isinstance(max_episode_steps, (int, np.integer)) or max_episode_steps < horizon:
        raise ValueError(
            f"max_episode_steps: {max_episode_steps!r}: the vector env truncates at the scenario's horizon, "
            f"{horizon}, and cannot cut an episode sooner: set `horizon` instead"
        )


def _num(n: Any) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"num_envs: {n!r}: must be an integer >= 1")
    return int(n)
