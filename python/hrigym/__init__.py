"""hrigym: human-robot interaction tasks simulated in MuJoCo, as Gymnasium environments.

Importing the package registers the environments (also available through Gymnasium's entry-point
plugin): ``hrigym/HandoverH2R-v0``, ``hrigym/HandoverR2H-v0`` and ``hrigym/Telemanip-v0``. Task
config fields are keyword arguments of ``gymnasium.make`` (for example
``action_mode="joint_targets"``, ``goal_jitter=0.05``, ``privileged=True``, or for telemanipulation
``network={"mean_delay": 0.1}``); unknown ones raise ``ValueError``.
"""

from __future__ import annotations

import gymnasium

from hrigym import _native
from hrigym.envs import HrigymEnv
from hrigym.vector import HrigymVectorEnv

__all__ = ["HrigymEnv", "HrigymVectorEnv", "register_envs", "TASKS", "TASK_SPECS"]

#: The Rust task registry, one dict per task (name, gym_id, summary, controllers, action_modes,
#: max_episode_steps, frame_skip, time_limit, default_config): the one source of these facts.
TASK_SPECS = {spec["name"]: spec for spec in _native.task_specs()}

TASKS = list(TASK_SPECS)


def register_envs() -> None:
    """Registers the hrigym environments with Gymnasium from the Rust registry (idempotent)."""
    for task, spec in TASK_SPECS.items():
        if spec["gym_id"] in gymnasium.registry:
            continue
        gymnasium.register(
            id=spec["gym_id"],
            entry_point="hrigym.envs:HrigymEnv",
            vector_entry_point="hrigym.vector:HrigymVectorEnv",
            max_episode_steps=spec["max_episode_steps"],
            kwargs={"task": task},
        )


register_envs()
