"""Env-steps/s of hrigym through Ray against the native vector env, on this machine, one run.

    python scripts/bench_ray.py [--task handover-r2h] [--steps 2000] [--workers 2]

(1) the native vector env (`HrigymVectorEnv`, `--workers` envs on as many threads) stepped with
random actions from one Python loop; (2) `--workers` Ray actors, each holding one `HrigymEnv`
and stepping `--fragment` steps per remote call (the way RLlib's env runners sample fragments);
(3) the same actors called once per step (a remote call per env step). Prints env-steps/s of
each and the ratios as JSON. Needs `pip install ".[ray]"`.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np


def native(task: str, n: int, steps: int) -> float:
    import hrigym

    vec = hrigym.HrigymVectorEnv(task=task, num_envs=n, threads=n)
    rng = np.random.default_rng(0)
    vec.reset(seed=0)
    t0 = time.perf_counter()
    for _ in range(steps // n):
        vec.step(rng.uniform(-1, 1, size=(n, vec.single_action_space.shape[0])))
    rate = (steps // n) * n / (time.perf_counter() - t0)
    vec.close()
    return rate


def main() -> None:
    import ray

    ap = argparse.ArgumentParser()
    ap.add_argument("--task", default="handover-r2h")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--fragment", type=int, default=200)
    a = ap.parse_args()

    @ray.remote(num_cpus=1)
    class Runner:
        def __init__(self, task: str, seed: int) -> None:
            import gymnasium

            import hrigym  # noqa: F401 - registers the envs in the worker

            self.env = gymnasium.make(hrigym.TASK_SPECS[task]["gym_id"])
            self.env.reset(seed=seed)
            self.rng = np.random.default_rng(seed)

        def sample(self, k: int) -> int:
            for _ in range(k):
                _, _, term, trunc, _ = self.env.step(self.rng.uniform(-1, 1, size=self.env.action_space.shape))
                if term or trunc:
                    self.env.reset()
            return k

    nat = native(a.task, a.workers, a.steps)
    ray.init(num_cpus=a.workers, include_dashboard=False, log_to_driver=False)
    runners = [Runner.remote(a.task, i) for i in range(a.workers)]
    ray.get([r.sample.remote(10) for r in runners])  # warm up
    per = a.steps // a.workers
    calls_per, k = max(1, per // a.fragment), min(per, a.fragment)
    t0 = time.perf_counter()
    ray.get([r.sample.remote(k) for r in runners for _ in range(calls_per)])
    frag = calls_per * k * a.workers / (time.perf_counter() - t0)
    calls = min(per, 500)
    t0 = time.perf_counter()
    for _ in range(calls):
        ray.get([r.sample.remote(1) for r in runners])
    single = calls * a.workers / (time.perf_counter() - t0)
    ray.shutdown()
    print(json.dumps({
        "task": a.task, "workers": a.workers,
        "native_vector_steps_per_s": nat,
        "ray_fragments_steps_per_s": frag, "fragment": a.fragment,
        "ray_per_step_calls_steps_per_s": single,
        "ratio_fragments_over_native": frag / nat,
        "ratio_per_step_over_native": single / nat,
    }))


if __name__ == "__main__":
    main()
