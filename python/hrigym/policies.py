"""Policies from Python, in Stable-Baselines3's ``predict`` shape.

``make(name, env, run=None, sample=False)`` returns a policy bound to an hrigym env (a single env from
``gymnasium.make``, wrapped or not, or the native vector env), for any name the command line's
``--controller`` knows for the env's task (``names(task)`` lists them):

- the scripted controllers (``oracle`` and ``reactive`` for the handovers, ``naive`` and ``oracle``
  for telemanipulation) are privileged: they read the bound env's world and the task's ground
  truth, not the observation they are given, so they are baselines and demonstrators, never a
  robot one could deploy (``policy.privileged`` is True);
- the observation-only policies the Rust side learns or builds (``bip``, ``ebip`` and
  ``kalman-ca`` for the handovers, ``predictive-attention`` and ``predictive-lstm`` for
  telemanipulation, ``ppo`` and ``trpo`` for every task) act on the observation
  passed to ``predict`` alone (``policy.privileged`` is False) and need an env made with
  ``privileged=False``; those that learned something load it from ``run`` (a ``hrigym train``
  run folder: ``bip`` for bip, ebip and kalman-ca on r2h; ``intent`` runs for the predictive
  policies; ``ppo``/``trpo`` runs). They are the
  same code as ``eval-controllers`` runs, evaluated in Rust without libtorch. The env resets
  their filters whenever an episode restarts (``reset`` or a vector env's autoreset).

``make("ppo", env, run=..., sample=True)`` (or ``"trpo"``) acts with actions drawn from the run's
Gaussian, ``mean + exp(log_std) * N(0, 1)`` clipped to [-1, 1], as its training rollouts acted
(SB3's ``predict(deterministic=False)``), from a generator seeded with each episode's reset seed (0
when ``reset`` got none); without ``sample`` it acts with the mean, as SB3's evaluation does. The
mode is fixed when the policy is made: ``predict``'s ``deterministic`` argument is accepted for
SB3's signature and ignored.

``policy.predict(observation, state=None, episode_start=None, deterministic=True)`` returns
``(action, None)``: one action of shape ``(action_len,)`` for a single env's observation, or
``(num_envs, action_len)`` for a vector env's batch. Call it with the observation the env just
returned: a scripted controller answers for the env's current state, and a filter expects the
episode's observations in order.
"""

from __future__ import annotations

import itertools
import os
from typing import Any

import numpy as np

from hrigym import TASK_SPECS, _native
from hrigym.envs import HrigymEnv
from hrigym.vector import HrigymVectorEnv

__all__ = ["LearnedPolicy", "ScriptedPolicy", "make", "names"]

_KEYS = itertools.count()


def names(task: str, privileged: bool | None = None) -> list[str]:
    """Everything that can drive ``task``: scripted controllers first; ``privileged`` filters."""
    if task not in TASK_SPECS:
        raise ValueError(f"unknown task {task!r}; valid: {', '.join(TASK_SPECS)}")
    return [n for n, p in _native.policy_names(task) if privileged is None or p == privileged]


def _bound(env: Any) -> HrigymEnv | HrigymVectorEnv:
    inner = getattr(env, "unwrapped", env)
    if not isinstance(inner, (HrigymEnv, HrigymVectorEnv)):
        raise TypeError(f"expected an hrigym env (HrigymEnv or HrigymVectorEnv), got {type(inner).__name__}")
    return inner


class _Bound:
    """A policy bound to one env: the shape of the observations it takes and the actions it gives."""

    def __init__(self, name: str, env: Any) -> None:
        self._env = _bound(env)
        self.name = name
        if isinstance(self._env, HrigymVectorEnv):
            self._shape = (self._env.num_envs, self._env.single_action_space.shape[0])
            self._obs_shape = (self._env.num_envs, self._env.single_observation_space.shape[0])
        else:
            self._shape = self._env.action_space.shape
            self._obs_shape = self._env.observation_space.shape

    def _check(self, observation) -> np.ndarray:
        obs = np.asarray(observation, dtype=np.float64)
        if obs.shape != self._obs_shape:
            raise ValueError(f"observation: expected shape {self._obs_shape}, got {obs.shape}")
        return obs


class ScriptedPolicy(_Bound):
    """A privileged scripted controller bound to one env; see the module docs."""

    privileged = True

    def __init__(self, name: str, env: Any) -> None:
        super().__init__(name, env)
        if isinstance(self._env, HrigymVectorEnv):
            self._act = lambda: self._env._vec.scripted_actions(name)
        else:
            self._act = lambda: self._env._env.scripted_action(name)
        # Fails now, with the valid names, if the task has no such controller.
        self._act()

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        self._check(observation)
        action = np.asarray(self._act(), dtype=np.float64)
        return action.reshape(self._shape), None


class LearnedPolicy(_Bound):
    """An observation-only policy of the Rust side bound to one env; see the module docs."""

    privileged = False

    def __init__(self, name: str, env: Any, run: str | os.PathLike | None = None, sample: bool = False) -> None:
        super().__init__(name, env)
        self.run = None if run is None else os.fspath(run)
        self.sample = bool(sample)
        self._key = f"{name}#{next(_KEYS)}"
        native = self._env._vec if isinstance(self._env, HrigymVectorEnv) else self._env._env
        native.add_policy(self._key, name, self.run, self.sample)
        if isinstance(self._env, HrigymVectorEnv):
            self._act = lambda obs: self._env._vec.policy_actions(self._key, obs)
        else:
            self._act = lambda obs: self._env._env.policy_action(self._key, obs)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        obs = np.ascontiguousarray(self._check(observation))
        return np.asarray(self._act(obs), dtype=np.float64).reshape(self._shape), None


def make(
    name: str, env: Any, run: str | os.PathLike | None = None, sample: bool = False
) -> ScriptedPolicy | LearnedPolicy:
    """The policy called ``name`` for ``env``; see the module docs."""
    task = _bound(env).task
    renamed = dict(_native.RENAMED)
    if name in renamed:
        raise ValueError(renamed[name])
    scripted = names(task, privileged=True)
    if name in scripted:
        if run is not None:
            raise ValueError(f"{name!r} is a scripted controller: it loads nothing from a run")
        if sample:
            raise ValueError(f"{name!r} is a scripted controller: it has no Gaussian to sample")
        return ScriptedPolicy(name, env)
    learned = names(task, privileged=False)
    if name not in learned:
        raise ValueError(
            f"unknown policy {name!r} for {task}; valid: {', '.join(scripted)} (scripted, privileged); "
            f"observation-only: {', '.join(learned)}"
        )
    return LearnedPolicy(name, env, run, sample)
