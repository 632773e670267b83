"""Policies from Python, in Stable-Baselines3's ``predict`` shape.

``make(name, env)`` returns a policy bound to an hrigym env (a single env from ``gymnasium.make``,
wrapped or not, or the native vector env): the scripted controllers the command line knows by name
(``TASK_SPECS[task]["controllers"]``: ``oracle`` and ``reactive`` for the handovers, ``naive`` and
``oracle`` for telemanipulation). They are privileged: they read the bound env's world and the
task's ground truth, not the observation they are given, so they are baselines and
demonstrators, never a robot one could deploy (``policy.privileged`` is True).

``policy.predict(observation, state=None, episode_start=None, deterministic=True)`` returns
``(action, None)``: one action of shape ``(action_len,)`` for a single env's observation, or
``(num_envs, action_len)`` for a vector env's batch, always for the env's current state (call it
with the observation the env just returned). The policies Rust learns (``fbip``, PPO/TRPO runs)
are not reachable from Python yet: they live in the ``hrigym-agents`` crate, which the extension
does not link.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hrigym import TASK_SPECS
from hrigym.envs import HrigymEnv
from hrigym.vector import HrigymVectorEnv

__all__ = ["ScriptedPolicy", "make", "names"]


def names(task: str) -> list[str]:
    """The scripted controllers of ``task``."""
    if task not in TASK_SPECS:
        raise ValueError(f"unknown task {task!r}; valid: {', '.join(TASK_SPECS)}")
    return list(TASK_SPECS[task]["controllers"])


def _bound(env: Any) -> HrigymEnv | HrigymVectorEnv:
    inner = getattr(env, "unwrapped", env)
    if not isinstance(inner, (HrigymEnv, HrigymVectorEnv)):
        raise TypeError(f"expected an hrigym env (HrigymEnv or HrigymVectorEnv), got {type(inner).__name__}")
    return inner


class ScriptedPolicy:
    """A privileged scripted controller bound to one env; see the module docs."""

    privileged = True

    def __init__(self, name: str, env: Any) -> None:
        self._env = _bound(env)
        self.name = name
        if isinstance(self._env, HrigymVectorEnv):
            self._act = lambda: self._env._vec.scripted_actions(name)
            self._shape = (self._env.num_envs, self._env.single_action_space.shape[0])
        else:
            self._act = lambda: self._env._env.scripted_action(name)
            self._shape = self._env.action_space.shape
        # Fails now, with the valid names, if the task has no such controller.
        self._act()

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        obs = np.asarray(observation, dtype=np.float64)
        want = (self._shape[0],) if len(self._shape) == 2 else ()
        if obs.ndim != len(want) + 1 or obs.shape[: len(want)] != want:
            raise ValueError(f"observation: expected {'a batch of ' + str(want[0]) if want else 'one'} observation(s), got shape {obs.shape}")
        action = np.asarray(self._act(), dtype=np.float64)
        return action.reshape(self._shape), None


def make(name: str, env: Any, **kwargs: Any) -> ScriptedPolicy:
    """The policy called ``name`` for ``env``; see the module docs."""
    if kwargs:
        raise ValueError(f"unexpected arguments for a scripted controller: {', '.join(kwargs)}")
    return ScriptedPolicy(name, env)
