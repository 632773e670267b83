"""``python -m hrigym.minari``: episodes of a policy in an hrigym env as a standard Minari dataset.

Collects ``--episodes`` episodes of ``--policy`` (a scripted controller of :mod:`hrigym.policies`)
in the registered env of ``--task`` with ``minari.DataCollector`` and writes dataset
``--dataset-id`` (default ``hrigym/<task>/<policy>-v0``) under ``--data-path`` (Minari's
``MINARI_DATASETS_PATH``; Minari's default folder otherwise). Episode k is reset with seed
``--seed + k``. The infos are recorded with one structure at reset and step, as Minari requires:
``success`` (bool) and ``time`` (float, s) (:class:`hrigym.wrappers.FixedInfo`). ``minari.load_dataset`` reads it
back and ``dataset.recover_environment()`` rebuilds the env (the id is in Gymnasium's registry once
``hrigym`` is installed). Needs the optional extra: ``pip install .[minari]``.

``--from-run RUN`` exports a ``bc`` or ``dagger`` run's aggregated dataset instead (the
``data.*`` tensors of its ``checkpoint.safetensors``): every recorded episode is replayed in the
run's env (its ``[learner.task_overrides]``) from its seed with the executed actions, and each
observation is checked against the recorded one, so a run whose env cannot be rebuilt is refused
rather than exported wrong. Episodes are in the order they first appear in the dataset (by
iteration, then as the envs started them); the infos add ``teacher_action`` (the teacher's label of that observation;
NaN at an episode's final observation, which has none), ``by_student`` (whether the student's
action was executed there) and ``iteration``.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import sys
import tomllib
from typing import Any

import gymnasium
import numpy as np

import hrigym
from hrigym.policies import make
from hrigym.wrappers import FixedInfo

__all__ = ["collect", "export_run", "main"]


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


class _Labelled(FixedInfo):
    """:class:`FixedInfo` plus the recorded episode's labels, checking each observation against
    the recorded one (set ``episode`` before each reset). Without an episode (the env that
    ``recover_environment`` rebuilds from the dataset's spec) it is :class:`FixedInfo`."""

    def __init__(self, env: gymnasium.Env) -> None:
        super().__init__(env)
        self.episode: dict[str, Any] | None = None
        self._k = 0

    def _info(self, info: dict[str, Any], obs) -> dict[str, Any]:
        e, k = self.episode, self._k
        if e is None:
            return info
        if k < len(e["obs"]) and not np.array_equal(np.asarray(obs, dtype=np.float32), e["obs"][k]):
            raise ValueError(
                f"{e['where']}: episode seed {e['seed']}, step {k}: the env's observation differs from the recorded one "
                "(the run's env settings cannot be rebuilt here)"
            )
        last = k >= len(e["obs"])
        label = np.full(e["labels"].shape[1], np.nan) if last else e["labels"][k].astype(np.float64)
        info = dict(info, teacher_action=label, by_student=np.bool_(False if last else e["by_student"][k]), iteration=np.int64(e["iteration"]))
        self._k += 1
        return info

    def reset(self, **kwargs: Any):
        self._k = 0
        obs, info = super().reset(**kwargs)
        return obs, self._info(info, obs)

    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        return obs, reward, terminated, truncated, self._info(info, obs)


def _run_episodes(run: pathlib.Path) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """The run's resolved learner config and its dataset's episodes (rows grouped by iteration
    and episode seed, in step order)."""
    from safetensors.numpy import load_file  # the optional extra

    cfg_path, ckpt = run / "config.toml", run / "checkpoint.safetensors"
    for f in (cfg_path, ckpt):
        if not f.is_file():
            raise ValueError(f"--from-run: {f} is missing (expected a bc or dagger run folder)")
    cfg = tomllib.loads(cfg_path.read_text())
    if cfg.get("algo") not in ("bc", "dagger"):
        raise ValueError(f"--from-run: {cfg_path}: algo = {cfg.get('algo')!r}; expected 'bc' or 'dagger' (a run with a dataset)")
    t = load_file(str(ckpt))
    for key in ("data.obs", "data.labels", "data.executed", "data.meta"):
        if key not in t:
            raise ValueError(f"--from-run: {ckpt} has no tensor {key!r}")
    obs, labels, executed, meta = t["data.obs"], t["data.labels"], t["data.executed"], t["data.meta"]
    n = len(obs)
    if not (len(labels) == len(executed) == n and meta.shape == (n, 4)):
        raise ValueError(f"--from-run: {ckpt}: data.* disagree in rows (obs {obs.shape}, labels {labels.shape}, executed {executed.shape}, meta {meta.shape}; expected meta ({n}, 4))")
    # data.meta rows: iteration, the episode seed's u64 bits as i64, step, by_student. The envs'
    # rows interleave; an episode is its (iteration, seed) rows in step order.
    seeds = meta[:, 1].astype(np.uint64)
    groups: dict[tuple[int, int], list[int]] = {}
    for i in range(n):
        groups.setdefault((int(meta[i, 0]), int(seeds[i])), []).append(i)
    episodes: list[dict[str, Any]] = []
    for (iteration, seed), rows in groups.items():
        rows = np.array(rows)[np.argsort(meta[rows, 2], kind="stable")]
        if not np.array_equal(meta[rows, 2], np.arange(len(rows))):
            raise ValueError(f"--from-run: {ckpt}: episode seed {seed} of iteration {iteration} is not whole (steps {meta[rows, 2][:5]}...)")
        episodes.append({
            "where": str(ckpt), "seed": seed, "iteration": iteration, "rows": rows,
            "obs": obs[rows], "labels": labels[rows], "executed": executed[rows], "by_student": meta[rows, 3] != 0,
        })
    return cfg, episodes


def export_run(run: str | os.PathLike, dataset_id: str, data_path: str | None = None):
    """Writes and returns the Minari dataset of a bc or dagger run's aggregated dataset; see the
    module docs."""
    import minari  # the optional extra

    run = pathlib.Path(run)
    cfg, episodes = _run_episodes(run)
    learner = cfg.get("learner", {})
    task = learner.get("task")
    if task not in hrigym.TASK_SPECS:
        raise ValueError(f"--from-run: {run / 'config.toml'}: learner.task = {task!r}; valid: {', '.join(hrigym.TASK_SPECS)}")
    if data_path is not None:
        os.environ["MINARI_DATASETS_PATH"] = os.path.abspath(data_path)
    labelled = _Labelled(gymnasium.make(hrigym.TASK_SPECS[task]["gym_id"], **learner.get("task_overrides", {})))
    env = minari.DataCollector(labelled, record_infos=True)
    for e in episodes:
        labelled.episode = e
        env.reset(seed=e["seed"])
        for k, action in enumerate(e["executed"]):
            _, _, terminated, truncated, _ = env.step(action.astype(np.float64))
            if (terminated or truncated) != (k == len(e["executed"]) - 1):
                raise ValueError(f"--from-run: episode seed {e['seed']} ended at step {k + 1} of the {len(e['executed'])} recorded")
    teacher = learner["teacher"]  # the resolved config names it
    dataset = env.create_dataset(
        dataset_id=dataset_id,
        algorithm_name=f"hrigym {cfg['algo']} (teacher '{teacher}', privileged; its labels in infos['teacher_action'])",
        author="hrigym",
        description=(
            f"The aggregated dataset of the {cfg['algo']} run {run.name} on {task}: {len(episodes)} episodes, "
            f"{sum(len(e['obs']) for e in episodes)} labelled states; actions are the executed ones (teacher or student)."
        ),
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
    ap.add_argument("--from-run", default=None, help="export this bc or dagger run's aggregated dataset instead")
    a = ap.parse_args(argv)
    try:
        if a.from_run is not None:
            dataset_id = a.dataset_id or f"hrigym/{pathlib.Path(a.from_run).resolve().name}/dataset-v0"
            ds = export_run(a.from_run, dataset_id, a.data_path)
        else:
            dataset_id = a.dataset_id or f"hrigym/{a.task}/{a.policy}-v0"
            ds = collect(a.task, a.policy, a.episodes, dataset_id, a.seed, a.data_path)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote Minari dataset {dataset_id}: {ds.total_episodes} episodes, {ds.total_steps} steps")
    return 0


if __name__ == "__main__":
    sys.exit(main())
