"""``python -m hrigym.minari``: episodes of a policy in an hrigym env as a standard Minari dataset.

Collects ``--episodes`` episodes of ``--policy`` (a scripted controller of :mod:`hrigym.policies`)
in the registered env of ``--task`` with ``minari.DataCollector`` and writes dataset
``--dataset-id`` (default ``hrigym/<task>/<policy>-v0``) under ``--data-path`` (Minari's
``MINARI_DATASETS_PATH``; Minari's default folder otherwise). Episode k is reset with seed
``--seed + k``. The infos are recorded with one structure at reset and step, as Minari requires:
``success`` (bool) and ``time`` (float, s) (:class:`hrigym.wrappers.FixedInfo`). ``minari.load_dataset`` reads it
back and ``dataset.recover_environment()`` rebuilds the env (the id is in Gymnasium's registry once
``hrigym`` is installed). Needs the optional extra: ``pip install .[minari]``.
"""

from __future__ import annotations

import argparse
import os
import sys

import gymnasium

import hrigym
from hrigym.policies import make
from hrigym.wrappers import FixedInfo

__all__ = ["collect", "main"]


def collect(task: str, policy: str, episodes: int, dataset_id: str, seed: int = 0, data_path: str | None = None):
    """Writes and returns the Minari dataset; see the module docs."""
    import minari  # the optional extra

    if task not in hrigym.TASK_SPECS:
        raise ValueError(f"--task: unknown task {task!r}; valid: {', '.join(hrigym.TASK_SPECS)}")
    if episodes < 1:
        raise ValueError(f"--episodes: expected at least 1, got {episodes}")
    if data_path is not None:
        os.environ["MINARI_DATASETS_PATH"] = os.path.abspath(data_path)
    env = minari.DataCollector(FixedInfo(gymnasium.make(hrigym.TASK_SPECS[task]["gym_id"])), record_infos=True)
    pol = make(policy, env)
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        done = False
        while not done:
            action, _ = pol.predict(obs)
            obs, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
    dataset = env.create_dataset(
        dataset_id=dataset_id,
        algorithm_name=f"hrigym scripted controller '{policy}' (privileged)",
        author="hrigym",
        description=f"{episodes} episodes of the privileged '{policy}' controller on {task}, seeds {seed}..{seed + episodes - 1}.",
    )
    env.close()
    return dataset


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m hrigym.minari", description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="handover-r2h")
    ap.add_argument("--policy", default="oracle")
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--dataset-id", default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--data-path", default=None)
    a = ap.parse_args(argv)
    dataset_id = a.dataset_id or f"hrigym/{a.task}/{a.policy}-v0"
    try:
        ds = collect(a.task, a.policy, a.episodes, dataset_id, a.seed, a.data_path)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote Minari dataset {dataset_id}: {ds.total_episodes} episodes, {ds.total_steps} steps")
    return 0


if __name__ == "__main__":
    sys.exit(main())
