"""Gymnasium wrappers of the hrigym envs.

:class:`FixedInfo` gives infos of one structure at reset and step (``success``: bool, ``time``:
float s), the form dataset recorders such as Minari's ``DataCollector`` require.
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np

__all__ = ["FixedInfo"]


class FixedInfo(gymnasium.Wrapper, gymnasium.utils.RecordConstructorArgs):
    """Infos of one structure at reset and step: ``success`` (bool) and ``time`` (float).
    Records its (empty) constructor arguments, so ``gymnasium.make`` can rebuild it from a spec."""

    def __init__(self, env: gymnasium.Env) -> None:
        gymnasium.utils.RecordConstructorArgs.__init__(self)
        gymnasium.Wrapper.__init__(self, env)

    def reset(self, **kwargs: Any):
        obs, _ = self.env.reset(**kwargs)
        return obs, {"success": np.bool_(False), "time": np.float64(0.0)}

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        fixed = {"success": np.bool_(bool(info.get("success", False))), "time": np.float64(info.get("time", 0.0))}
        return obs, reward, terminated, truncated, fixed
