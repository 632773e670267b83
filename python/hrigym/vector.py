"""The native vector environment: one Python call steps every world in Rust (GIL released)."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from hrigym import _native
from hrigym._config import check_actions, check_options, check_positive_int, check_seed, config_json, default_scene, observation_bound


class HrigymVectorEnv(VectorEnv):
    """``num_envs`` copies of a task sharing one MuJoCo model, stepped on ``threads`` threads.

    Autoreset is Gymnasium's next-step mode: the step after an episode ends resets that
    environment and ignores its action. ``step`` writes into preallocated arrays that the next step
    overwrites; copy them to keep them.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 2,
        task: str = "handover-h2r",
        threads: int = 2,
        scene: str | None = None,
        action_mode: str | dict[str, Any] | None = None,
        frame_skip: int | None = None,
        time_limit: float | None = None,
        render_mode: str | None = None,
        max_episode_steps: int | None = None,
        **task_kwargs: Any,
    ) -> None:
        if render_mode is not None:
            raise ValueError("the native vector env does not render; use single environments")
        self.num_envs = check_positive_int(num_envs, "num_envs")
        threads = check_positive_int(threads, "threads")
        # Gymnasium's registry passes the episode length; the native env enforces it.
        cfg = config_json(action_mode, frame_skip, time_limit, task_kwargs, max_episode_steps)
        #: The task name (a ``TASK_SPECS`` key).
        self.task = task
        self._vec = _native.NativeVecEnv(task, cfg, scene or default_scene(), self.num_envs, int(threads))
        self.single_observation_space = spaces.Box(-observation_bound(task), observation_bound(task), shape=(self._vec.observation_len,), dtype=np.float64)
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(self._vec.action_len,), dtype=np.float64)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = None
        self._rng = np.random.default_rng()
        # Preallocated outputs, overwritten by every step (as SyncVectorEnv(copy=False) does).
        self._obs = np.zeros(self.observation_space.shape, dtype=np.float64)
        self._rewards = np.zeros(self.num_envs, dtype=np.float64)
        self._terminated = np.zeros(self.num_envs, dtype=np.bool_)
        self._truncated = np.zeros(self.num_envs, dtype=np.bool_)

    def reset(self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None):
        check_options(options)
        if isinstance(seed, (list, tuple)):
            if len(seed) != self.num_envs:
                raise ValueError(f"seed: a list needs one seed per env ({self.num_envs}), got {len(seed)}")
            seeds = [check_seed(s, f"seed[{i}]") for i, s in enumerate(seed)]
            self._rng = np.random.default_rng(seeds)
            return self._vec.reset_each(seeds), {}
        if seed is None:
            seed = int(self._rng.integers(0, 2**62))
        seed = check_seed(seed, count=self.num_envs)
        self._rng = np.random.default_rng(seed)
        obs = self._vec.reset(seed)
        return obs, {}

    def step(self, actions):
        a = check_actions(actions, self.action_space.shape)
        infos = self._vec.step_into(a, self._obs, self._rewards, self._terminated, self._truncated)
        return self._obs, self._rewards, self._terminated, self._truncated, batch_infos(infos, self.num_envs)

    def close_extras(self, **kwargs: Any) -> None:
        """Frees the native envs now (``close()`` calls it); every later call raises RuntimeError."""
        self._vec.close()


#: Info keys whose values may be ``None`` or a string; batched as object arrays.
OBJECT_KEYS = ("failure", "diverged", "execution_time")


def batch_infos(infos: list[dict[str, Any]], num_envs: int) -> dict[str, Any]:
    """Gymnasium's vector info from one dict per env: one array per key that any env reported, and
    a boolean mask ``_key`` saying which envs reported it.

    Not every env reports every key: ``closest_handover`` is absent from the step that resets an
    env (its episode has no step yet) while the others report it. Where an env did not report a
    key its entry is what Gymnasium's own vector envs put there: 0 of the array's type for numbers
    and booleans, ``None`` in object arrays.
    """
    if len(infos) != num_envs:
        raise ValueError(f"info: expected one dict per env ({num_envs}), got {len(infos)}")
    keys: dict[str, None] = {}
    for i in infos:
        keys.update(dict.fromkeys(i))
    info: dict[str, Any] = {}
    for k in keys:
        mask = np.array([k in i for i in infos], dtype=np.bool_)
        present = [i[k] for i in infos if k in i]
        if k in OBJECT_KEYS or not all(isinstance(v, (bool, int, float, np.number, np.bool_)) for v in present):
            values = np.full(num_envs, None, dtype=object)
        else:
            values = np.zeros(num_envs, dtype=np.asarray(present).dtype)
        for e, i in enumerate(infos):
            if k in i:
                values[e] = i[k]
        info[k] = values
        info[f"_{k}"] = mask
    return info
