"""Keyword arguments to the JSON task config the native module parses (unknown fields refused)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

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


def config_json(action_mode: str | None, frame_skip: int | None, time_limit: float | None, task_kwargs: dict[str, Any], max_steps: int | None = None) -> str:
    """Builds the native config: task fields (nested settings as dicts) plus an ``env`` section.

    ``None`` keeps the Rust default (the task's own action mode, the env's frame skip and time
    limit), so no default is restated here.
    """
    cfg: dict[str, Any] = dict(task_kwargs)
    modes = action_modes()
    if action_mode == "ee_delta":
        # The step limits keep the Rust defaults (ActionMode::EeDelta's serde defaults).
        cfg["action_mode"] = {"ee_delta": {}}
    elif action_mode in modes:
        cfg["action_mode"] = action_mode
    elif action_mode is not None:
        raise ValueError(f"action_mode must be one of {', '.join(modes)} or None, got {action_mode!r}")
    env: dict[str, Any] = {"max_steps": None if max_steps is None else int(max_steps)}
    if frame_skip is not None:
        env["frame_skip"] = int(frame_skip)
    if time_limit is not None:
        env["time_limit"] = float(time_limit)
    cfg["env"] = env
    return json.dumps(cfg)
