"""Stable-Baselines3 on the native vector env: :class:`VecEnv`.

SB3 steps its envs through a ``VecEnv``. Its ``DummyVecEnv`` calls each env's Python
``step`` in turn; :class:`VecEnv` steps all N copies in one native call
(:class:`airis.UavIrsVectorEnv`, same-step autoreset), so SB3 pays Python once per
step of the batch, not once per env. It follows ``DummyVecEnv``'s conventions: copy
``i`` is seeded with ``seed + i`` (``PPO(..., seed=s)`` or ``venv.seed(s)``), an ended
copy resets in the step that ends it, with ``info["terminal_observation"]`` and
``info["TimeLimit.truncated"]``; observations and rewards are ``float32``. So SB3 PPO
learns the same, bit for bit, through :class:`VecEnv` as through ``DummyVecEnv`` over
``gymnasium.make`` envs with ``dtype=numpy.float32`` (a test says so). Wrap it in
``VecMonitor`` for episode statistics, and in ``VecNormalize`` as any ``VecEnv``.

Importing this module needs ``stable_baselines3``; ``import airis`` does not.
"""

from __future__ import annotations

from typing import Any, List, Optional, Sequence

import numpy as np

try:
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv as _SB3VecEnv
except ImportError as e:  # pragma: no cover - exercised only without SB3
    raise ImportError("airis.sb3 needs Stable-Baselines3: pip install stable-baselines3") from e

from gymnasium.vector import AutoresetMode

from .vector import UavIrsVectorEnv

__all__ = ["VecEnv"]


class VecEnv(_SB3VecEnv):
    """An SB3 ``VecEnv`` of ``num_envs`` copies of :class:`airis.UavIrsEnv` with one
    scenario (``config`` and ``overrides`` as for the env), stepped in Rust.

    ``dtype`` is the observation and action type, ``float32`` by default (SB3's).
    ``infos``: ``False`` (the default) gives each step's info dicts only SB3's own keys
    (``terminal_observation``, ``TimeLimit.truncated`` when a copy ends), which is
    what SB3's algorithms read; ``True`` adds the env's info (``rates_mbps``,
    ``energy_j``, ...) to every copy's dict, at the cost of building N dicts a step.
    """

    def __init__(self, num_envs: int, config: Any = None, dtype: Any = np.float32, infos: bool = False, **overrides: Any) -> None:
        # copy=True: SB3 keeps the last observation across the next step (PPO stores
        # `_last_obs` after stepping), so it must not alias the env's buffer.
        self._venv = UavIrsVectorEnv(num_envs, config, autoreset_mode=AutoresetMode.SAME_STEP, copy=True, dtype=dtype, **overrides)
        self._config, self._overrides = config, overrides
        self._with_infos = bool(infos)
        self._actions: Optional[np.ndarray] = None
        self._template = None
        super().__init__(num_envs, self._venv.single_observation_space, self._venv.single_action_space)

    # -- SB3's VecEnv interface ------------------------------------------------------

    def reset(self):
        seeds = list(self._seeds)
        if any(self._options):
            raise ValueError(f"options: {self._options}: this env takes no reset options")
        obs, infos = self._venv.reset(seed=seeds)
        self.reset_infos = self._split(infos)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        obs, rewards, terminated, truncated, infos = self._venv.step(self._actions)
        dones = terminated | truncated
        out = self._split(infos) if self._with_infos else [{} for _ in range(self.num_envs)]
        if dones.any():
            final = infos["final_obs"]
            for i in np.flatnonzero(dones):
                out[i]["terminal_observation"] = final[i]
                out[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        return obs, rewards.astype(np.float32), dones, out

    def close(self) -> None:
        self._venv.close()

    def get_attr(self, attr_name: str, indices=None) -> List[Any]:
        """An attribute of the copies (they share one scenario, so one value for all):
        ``render_mode`` is ``None``; anything else is read from one
        :class:`airis.UavIrsEnv` of the same scenario (``config``, ``city``, ``spec``...)."""
        n = len(self._indices(indices))
        if attr_name == "render_mode":
            return [None] * n
        return [getattr(self._single(), attr_name)] * n

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        raise AttributeError(
            f"set_attr({attr_name!r}): the copies live in Rust and share one scenario; build a new VecEnv instead"
        )

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> List[Any]:
        raise AttributeError(f"env_method({method_name!r}): the copies live in Rust; call it on an airis.UavIrsEnv")

    def env_is_wrapped(self, wrapper_class, indices=None) -> List[bool]:
        return [False] * len(self._indices(indices))

    # -- helpers -------------------------------------------------------------------

    def _single(self):
        if self._template is None:
            from .envs import UavIrsEnv

            self._template = UavIrsEnv(self._config, **self._overrides)
        return self._template

    def _indices(self, indices) -> Sequence[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    def _split(self, infos: dict) -> List[dict]:
        """The vector env's info arrays as one dict per copy."""
        keys = [k for k in infos if not k.startswith("_") and k not in ("final_obs", "final_info")]
        return [{k: infos[k][i] for k in keys} for i in range(self.num_envs)]
