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

__all__ = ["HrigymEnv", "HrigymVectorEnv", "register_envs", "TASKS"]

TASKS = list(_native.TASKS)

_IDS = {
    "hrigym/HandoverH2R-v0": "handover-h2r",
    "hrigym/HandoverR2H-v0": "handover-r2h",
    "hrigym/Telemanip-v0": "telemanip",
}

#: Episode length in environment steps (8 s at 50 Hz).
MAX_EPISODE_STEPS = 400


def register_envs() -> None:
    """Registers the hrigym environments with Gymnasium (idempotent)."""
    for env_id, task in _IDS.items():
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(
            id=env_id,
            entry_point="hrigym.envs:HrigymEnv",
            vector_entry_point="hrigym.vector:HrigymVectorEnv",
            max_episode_steps=MAX_EPISODE_STEPS,
            kwargs={"task": task},
        )


register_envs()
