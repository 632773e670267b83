"""RLlib PPO on an hrigym task, with hrigym's native vector env inside each RLlib env runner.

Needs the optional extra ``pip install ".[rllib]"`` (``ray[rllib]`` 2.61.0 and an importable PyTorch;
RLlib 2.61 pins ``gymnasium==1.2.2``, so use its own venv, see docs/python.md). The env reaches Ray's
workers through ``ray.tune.registry.register_env`` (Gymnasium's registry is per process). RLlib
registers the creator with a ``vector_entry_point`` that passes ``num_envs`` in the env config, so
with ``--vectorize native`` (``gym_env_vectorize_mode=VECTOR_ENTRY_POINT``) each env runner builds one
``HrigymVectorEnv`` that steps its worlds in Rust with the GIL released; ``--vectorize sync`` gives
RLlib's default, Gymnasium's ``SyncVectorEnv`` over single envs, for comparison.

Each iteration prints RLlib's episode return, the env steps sampled and the sampling rate; the last
line is a JSON summary (iterations, env steps, median env-steps/s of sampling, mean return of the
last iteration, the episodes' success rate from the envs' ``success`` info). Example:

    .venv-rllib/bin/python examples/rllib_ppo.py --task handover-r2h --iterations 5 --vectorize native
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from typing import Any

import gymnasium as gym

TASKS = {"handover-r2h": "hrigym/HandoverR2H-v0", "handover-h2r": "hrigym/HandoverH2R-v0", "telemanip": "hrigym/Telemanip-v0"}


def make_creator(task: str, threads: int):
    """The env creator RLlib's workers call: a vector env when RLlib asks for ``num_envs``."""

    def creator(config: dict[str, Any]):
        import hrigym  # registers the envs in this worker's Gymnasium registry

        cfg = dict(config)
        n = cfg.pop("num_envs", None)
        if n is None:
            return gym.make(TASKS[task], **cfg)
        return hrigym.HrigymVectorEnv(num_envs=int(n), task=task, threads=threads, **cfg)

    return creator


def success_callback():
    from ray.rllib.callbacks.callbacks import RLlibCallback

    class Success(RLlibCallback):
        """Logs each finished episode's ``success`` info as ``env_runners/success``."""

        def on_episode_end(self, *, episode, metrics_logger=None, **kwargs) -> None:
            infos = episode.get_infos()
            if infos and metrics_logger is not None:
                metrics_logger.log_value("success", float(bool(infos[-1].get("success", False))), reduce="mean")

    return Success


def main(argv: list[str] | None = None) -> dict[str, Any]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="handover-r2h", choices=sorted(TASKS))
    ap.add_argument("--iterations", type=int, default=5)
    ap.add_argument("--vectorize", choices=["native", "sync"], default="native")
    ap.add_argument("--env-runners", type=int, default=1, help="remote env runners (0: sample in the driver)")
    ap.add_argument("--envs-per-runner", type=int, default=2)
    ap.add_argument("--threads", type=int, default=2, help="Rust threads of each native vector env")
    ap.add_argument("--batch", type=int, default=2048, help="train_batch_size_per_learner")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    if a.iterations < 1 or a.envs_per_runner < 1 or a.env_runners < 0 or a.batch < 64:
        raise SystemExit("--iterations and --envs-per-runner must be >= 1, --env-runners >= 0, --batch >= 64")

    import ray
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.tune.registry import register_env

    ray.init(num_cpus=max(2, a.env_runners + 1), include_dashboard=False, log_to_driver=False)
    name = f"hrigym-{a.task}"
    register_env(name, make_creator(a.task, a.threads))
    mode = gym.VectorizeMode.VECTOR_ENTRY_POINT if a.vectorize == "native" else gym.VectorizeMode.SYNC
    config = (
        PPOConfig()
        .environment(name)
        .env_runners(
            num_env_runners=a.env_runners,
            num_envs_per_env_runner=a.envs_per_runner,
            gym_env_vectorize_mode=mode,
            rollout_fragment_length="auto",
        )
        .training(train_batch_size_per_learner=a.batch, minibatch_size=256, num_epochs=5, lr=3e-4)
        .callbacks(success_callback())
        .debugging(seed=a.seed)
    )
    algo = config.build_algo()
    rates, ret, success, steps = [], float("nan"), float("nan"), 0
    try:
        for it in range(1, a.iterations + 1):
            t0 = time.perf_counter()
            r = algo.train()
            wall = time.perf_counter() - t0
            runners = r.get("env_runners", {})
            sampled = runners.get("num_env_steps_sampled", 0)
            steps = r.get("num_env_steps_sampled_lifetime", runners.get("num_env_steps_sampled_lifetime", steps))
            sample_s = r.get("timers", {}).get("env_runner_sampling_timer", float("nan"))
            rate = sampled / sample_s if sample_s and sample_s == sample_s else float("nan")
            rates.append(rate)
            ret = runners.get("episode_return_mean", float("nan"))
            success = runners.get("success", success)
            print(f"iteration {it}: return {ret:.2f}, env steps {steps}, sampling {rate:.0f} env-steps/s, iteration {wall:.1f} s", flush=True)
    finally:
        algo.stop()
        ray.shutdown()
    out = {
        "task": a.task,
        "vectorize": a.vectorize,
        "env_runners": a.env_runners,
        "envs_per_runner": a.envs_per_runner,
        "iterations": a.iterations,
        "env_steps": steps,
        "sampling_env_steps_per_s_median": statistics.median(rates),
        "episode_return_mean": ret,
        "success_rate": success,
    }
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
