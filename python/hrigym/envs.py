"""The single Gymnasium environment over the Rust ``NativeEnv``."""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from hrigym import _native
from hrigym._config import config_json, default_scene


class HrigymEnv(gymnasium.Env):
    """An hrigym task. Observations and actions are float64 vectors; actions lie in [-1, 1]."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(
        self,
        task: str = "handover-h2r",
        render_mode: str | None = None,
        scene: str | None = None,
        action_mode: str | None = None,
        frame_skip: int = 10,
        time_limit: float = 8.0,
        width: int = 640,
        height: int = 480,
        camera: str = "front",
        **task_kwargs: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.render_mode = render_mode
        size = (int(width), int(height)) if render_mode == "rgb_array" else None
        self._env = _native.NativeEnv(task, config_json(action_mode, frame_skip, time_limit, task_kwargs), scene or default_scene(), size, camera)
        n, a = self._env.observation_len, self._env.action_len
        self.observation_space = spaces.Box(-_native.OBS_BOUND, _native.OBS_BOUND, shape=(n,), dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(a,), dtype=np.float64)
        self.metadata = dict(self.metadata, render_fps=int(round(1.0 / self._env.dt)))
        self._seeded = False

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if seed is not None:
            native_seed: int | None = int(seed)
        elif not self._seeded:
            native_seed = int(self.np_random.integers(0, 2**62))
        else:
            native_seed = None
        self._seeded = True
        obs = self._env.reset(native_seed)
        return obs, {}

    def step(self, action):
        a = np.asarray(action)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action has shape {a.shape}, expected {self.action_space.shape}")
        if not np.issubdtype(a.dtype, np.floating) and not np.issubdtype(a.dtype, np.integer):
            raise ValueError(f"action has dtype {a.dtype}, expected a real number type")
        obs, reward, terminated, truncated, info = self._env.step(np.ascontiguousarray(a, dtype=np.float64))
        return obs, float(reward), bool(terminated), bool(truncated), info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return self._env.render()
