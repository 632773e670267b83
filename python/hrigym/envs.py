"""The single Gymnasium environment over the Rust ``NativeEnv``."""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from hrigym import _native
from hrigym._config import check_actions, check_options, check_positive_int, check_seed, config_json, default_scene, observation_bound


class HrigymEnv(gymnasium.Env):
    """An hrigym task. Observations and actions are float64 vectors; actions lie in [-1, 1].

    ``frame_skip`` and ``time_limit`` default to the Rust env's (10 physics steps of 2 ms, 8 s).
    With ``overlay=True``, ``render()`` draws the task's true goal and whatever was last given to
    :meth:`set_overlay` (predicted goals, a forecast path, a gaze ray, a text line) into the scene.
    ``observation_layout`` names the observation's segments. ``action_mode`` is a mode's name
    (``"ee_delta"``, ``"joint_targets"``, ``"hand_targets"``) or a mode with its settings, as in
    the TOML config: ``{"ee_delta": {"track": True}}`` closes the loop on a commanded palm pose.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(
        self,
        task: str = "handover-h2r",
        render_mode: str | None = None,
        scene: str | None = None,
        action_mode: str | dict[str, Any] | None = None,
        frame_skip: int | None = None,
        time_limit: float | None = None,
        width: int = 640,
        height: int = 480,
        camera: str = "front",
        overlay: bool = False,
        **task_kwargs: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.render_mode = render_mode
        size = (check_positive_int(width, "width"), check_positive_int(height, "height")) if render_mode == "rgb_array" else None
        #: The task name (a ``TASK_SPECS`` key).
        self.task = task
        self._env = _native.NativeEnv(task, config_json(action_mode, frame_skip, time_limit, task_kwargs), scene or default_scene(), size, camera)
        n, a = self._env.observation_len, self._env.action_len
        self.observation_space = spaces.Box(-observation_bound(task), observation_bound(task), shape=(n,), dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(a,), dtype=np.float64)
        self.metadata = dict(self.metadata, render_fps=int(round(1.0 / self._env.dt)))
        self._seeded = False
        self._overlay: dict[str, Any] | None = {} if overlay else None
        #: (name, length, privileged) of each observation segment, in order.
        self.observation_layout = [tuple(s) for s in self._env.observation_layout]

    def set_overlay(self, goals=None, path=None, gaze=None, text=None) -> None:
        """What ``render()`` draws next (needs ``overlay=True``): ``goals`` as (x, y, z, p) rows,
        ``path`` as (x, y, z) rows, ``gaze`` as (eye, fixation), ``text`` a short ASCII line."""
        if self._overlay is None:
            raise ValueError("set_overlay needs the env made with overlay=True")
        d: dict[str, Any] = {}
        if goals is not None:
            d["goals"] = [[float(v) for v in g] for g in goals]
        if path is not None:
            d["path"] = [[float(v) for v in p] for p in path]
        if gaze is not None:
            d["gaze"] = ([float(v) for v in gaze[0]], [float(v) for v in gaze[1]])
        if text is not None:
            d["text"] = str(text)
        self._overlay = d

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        check_options(options)
        if seed is not None:
            seed = check_seed(seed)
        super().reset(seed=seed)
        if seed is not None:
            native_seed: int | None = seed
        elif not self._seeded:
            native_seed = int(self.np_random.integers(0, 2**62))
        else:
            native_seed = None
        self._seeded = True
        obs = self._env.reset(native_seed)
        return obs, {}

    def step(self, action):
        a = check_actions(action, self.action_space.shape)
        obs, reward, terminated, truncated, info = self._env.step(a)
        return obs, float(reward), bool(terminated), bool(truncated), info

    def render(self):
        if self._env.closed:
            raise RuntimeError("the environment is closed (close() was called)")
        if self.render_mode != "rgb_array":
            return None
        return self._env.render(self._overlay)

    def close(self) -> None:
        """Frees the native env and its renderer now; every later call raises RuntimeError."""
        self._env.close()
        super().close()
