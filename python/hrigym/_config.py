"""Keyword arguments to the JSON task config the native module parses (unknown fields refused)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from hrigym import _native

#: The scene shipped with the checkout this package was built from.
DEFAULT_SCENE = str(Path(_native.__file__).resolve().parent / "assets" / "scene.xml")


def default_scene() -> str:
    """The scene file: the packaged copy if present, else the source checkout's."""
    packaged = Path(DEFAULT_SCENE)
    if packaged.is_file():
        return str(packaged)
    return _native.SOURCE_SCENE


def action_modes() -> tuple[str, ...]:
    """Every action mode some task accepts (from the Rust registry)."""
    modes: list[str] = []
    for spec in _native.task_specs():
        modes.extend(m for m in spec["action_modes"] if m not in modes)
    return tuple(modes)


def config_json(action_mode: str | dict[str, Any] | None, frame_skip: int | None, time_limit: float | None, task_kwargs: dict[str, Any], max_steps: int | None = None) -> str:
    """Builds the native config: task fields (nested settings as dicts) plus an ``env`` section.

    ``None`` keeps the Rust default (the task's own action mode, the env's frame skip and time
    limit), so no default is restated here.
    """
    cfg: dict[str, Any] = dict(task_kwargs)
    modes = action_modes()
    if action_mode == "ee_delta":
        # The step limits keep the Rust defaults (ActionMode::EeDelta's serde defaults).
        cfg["action_mode"] = {"ee_delta": {}}
    elif isinstance(action_mode, dict):
        # A mode with its settings, as in the TOML config: {"ee_delta": {"track": True}} for the
        # closed-loop palm tracking. The Rust side checks it and names a wrong field.
        cfg["action_mode"] = action_mode
    elif action_mode in modes:
        cfg["action_mode"] = action_mode
    elif action_mode is not None:
        raise ValueError(f"action_mode must be one of {', '.join(modes)} or None, got {action_mode!r}")
    env: dict[str, Any] = {"max_steps": None if max_steps is None else check_positive_int(max_steps, "max_episode_steps")}
    if frame_skip is not None:
        env["frame_skip"] = check_positive_int(frame_skip, "frame_skip")
    if time_limit is not None:
        env["time_limit"] = check_time(time_limit, "time_limit")
    cfg["env"] = env
    check_finite(cfg, "")
    return json.dumps(cfg, allow_nan=False)


def check_finite(value: Any, where: str) -> None:
    """Raises ValueError naming the first NaN or infinite number in a nested config (JSON has none)."""
    if isinstance(value, dict):
        for key, item in value.items():
            check_finite(item, f"{where}.{key}" if where else str(key))
    elif isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            check_finite(item, f"{where}[{i}]")
    elif isinstance(value, (float, np.floating)) and not math.isfinite(float(value)):
        raise ValueError(f"{where} must be a finite number, got {value!r}")


#: Largest seed: the Rust generators take 64-bit seeds.
MAX_SEED = 2**64 - 1


def check_seed(seed: Any, what: str = "seed", count: int = 1) -> int:
    """A seed as an int in 0..2**64 - count (env i of a batch uses seed + i), or ValueError."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise ValueError(f"{what} must be an integer, got {seed!r}")
    seed = int(seed)
    if not 0 <= seed <= MAX_SEED - (count - 1):
        raise ValueError(f"{what} must be in 0..{MAX_SEED - (count - 1)} (64-bit, {count} env(s) use seed + i), got {seed}")
    return seed


def check_positive_int(value: Any, what: str) -> int:
    """A positive int, or ValueError naming the argument."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or int(value) < 1:
        raise ValueError(f"{what} must be a positive integer, got {value!r}")
    return int(value)


def check_time(value: Any, what: str) -> float | None:
    """None or a finite positive number of seconds, or ValueError naming the argument."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) or not math.isfinite(value) or value <= 0:
        raise ValueError(f"{what} must be a finite positive number of seconds, got {value!r}")
    return float(value)


def check_options(options: dict[str, Any] | None) -> None:
    """hrigym's reset takes no options: any key is an error rather than silently ignored."""
    if options:
        raise ValueError(f"reset options: unknown key(s) {sorted(options)}; hrigym envs take none")


def check_actions(actions: Any, shape: tuple[int, ...]) -> np.ndarray:
    """Actions as a contiguous float64 array of `shape`; real numbers only (no bool, complex,
    str or object), the same rule for single and vector envs."""
    a = np.asarray(actions)
    if a.shape != shape:
        what = "actions have" if len(shape) == 2 else "action has"
        raise ValueError(f"{what} shape {a.shape}, expected {shape}")
    if a.dtype == np.bool_ or not (np.issubdtype(a.dtype, np.floating) or np.issubdtype(a.dtype, np.integer)):
        raise ValueError(f"action has dtype {a.dtype}, expected a real number type")
    return np.ascontiguousarray(a, dtype=np.float64)


def observation_bound(task: str) -> float:
    """The bound of ``task``'s observation space: the task registry's ``observation_bound``."""
    for spec in _native.task_specs():
        if spec["name"] == task:
            return float(spec["observation_bound"])
    raise ValueError(f"task: unknown {task!r}; valid: {', '.join(s['name'] for s in _native.task_specs())}")
