"""Learned phases on a b-bit surface as a ``MultiDiscrete`` action.

On a surface with ``[channel.irs] bits = b`` (docs/model.md, H1), every learned phase
is rounded to one of the ``L = 2**b`` levels ``2 pi k / L``. The env's own action stays
the Box ``[-1, 1]^(3 + M)`` (entry ``a_i`` means the level nearest to ``pi a_i``), so
every Box learner can use it. :class:`DiscretePhases` gives learners with a discrete
head the same env as ``Dict(move=Box(-1, 1, (3,)), phases=MultiDiscrete([L] * M))``:
level ``k`` of element ``i`` is sent as ``a_i = 2 k / L`` (wrapped to ``[-1, 1)``),
which the env rounds back to exactly that level.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

__all__ = ["DiscretePhases", "phase_levels"]


def phase_levels(config: dict) -> int:
    """The number of phase levels ``2**bits`` of a scenario dict (``env.config``), or 0
    for continuous phases."""
    bits = int(config.get("channel", {}).get("irs", {}).get("bits", 0))
    return 0 if bits == 0 else 2**bits


class DiscretePhases(gym.ActionWrapper):
    """A learned-phase UAV-IRS env on a b-bit surface, with the phases as a
    ``MultiDiscrete`` of M variables with ``2**b`` levels each (module docs).

    Raises ``ValueError`` when the env does not learn its phases or its surface has
    continuous phases."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        config = env.unwrapped.config
        if config.get("phase_mode") != "learned":
            raise ValueError("phase_mode: the env must learn its phases (phase_mode = \"learned\")")
        levels = phase_levels(config)
        if levels == 0:
            raise ValueError("channel.irs.bits: 0 (continuous phases); a MultiDiscrete view needs 1 to 8 bits")
        m = env.action_space.shape[0] - 3
        self.levels = levels
        self.action_space = gym.spaces.Dict(
            {
                "move": gym.spaces.Box(-1.0, 1.0, (3,), dtype=np.float64),
                "phases": gym.spaces.MultiDiscrete(np.full(m, levels, dtype=np.int64)),
            }
        )

    def action(self, action: Any) -> np.ndarray:
        """The env's Box action for ``{"move": (3,), "phases": (M,) levels}``."""
        k = np.asarray(action["phases"], dtype=np.int64)
        if k.shape != self.action_space["phases"].shape or np.any(k < 0) or np.any(k >= self.levels):
            raise ValueError(f"phases: must be {self.action_space['phases'].shape[0]} integers in 0..{self.levels - 1}")
        a = 2.0 * k / self.levels
        a = np.where(a >= 1.0, a - 2.0, a)
        return np.concatenate([np.asarray(action["move"], dtype=np.float64).reshape(3), a])
