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


#: Action modes by name (``None`` keeps the task's default: ``ee_delta`` for the handover tasks,
#: ``hand_targets`` for telemanipulation).
ACTION_MODES = ("ee_delta", "joint_targets", "hand_targets")


def config_json(action_mode: str | None, frame_skip: int, time_limit: float, task_kwargs: dict[str, Any], max_steps: int | None = None) -> str:
    """Builds the native config: task fields (nested settings as dicts) plus an ``env`` section."""
    cfg: dict[str, Any] = dict(task_kwargs)
    if action_mode == "ee_delta":
        # The step limits keep the Rust defaults (ActionMode::EeDelta's serde defaults).
        cfg["action_mode"] = {"ee_delta": {}}
    elif action_mode in ("joint_targets", "hand_targets"):
        cfg["action_mode"] = action_mode
    elif action_mode is not None:
        raise ValueError(f"action_mode must be one of {', '.join(ACTION_MODES)} or None, got {action_mode!r}")
    cfg["env"] = {"frame_skip": int(frame_skip), "time_limit": float(time_limit), "max_steps": None if max_steps is None else int(max_steps)}
    return json.dumps(cfg)
