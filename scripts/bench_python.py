#!/usr/bin/env python3
"""Python-face benchmark: Python stepping against the Rust env, and the native vector env against
Gymnasium's SyncVectorEnv of the same single envs. Prints medians and ratios (one JSON with --json).

Run from the repository root after `pip install .` (scripts/test.sh does that):
    .venv/bin/python scripts/bench_python.py [--json]
"""
import argparse
import json
import statistics
import subprocess
import time

import gymnasium
import numpy as np

import hrigym  # noqa: F401

TASK_ID = "hrigym/HandoverH2R-v0"


def rate(fn, steps, repeats):
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(steps)
        rates.append(steps / (time.perf_counter() - t0))
    return statistics.median(rates)


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--json", action="store_true")
    p.add_argument("--steps", type=int, default=400)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--envs", type=int, default=8)
    a = p.parse_args()

    rust = json.loads(subprocess.check_output(["./target/release/hrigym", "bench", "env", "--json", "--repeats", str(a.repeats), "--steps", str(a.steps)]))
    env = gymnasium.make(TASK_ID).unwrapped
    zero = np.zeros(env.action_space.shape)
    env.reset(seed=0)

    def single(n):
        for _ in range(n):
            _, _, term, trunc, _ = env.step(zero)
            if term or trunc:
                env.reset()

    py_single = rate(single, a.steps, a.repeats)
    native = gymnasium.make_vec(TASK_ID, num_envs=a.envs, vectorization_mode="vector_entry_point", threads=2)
    sync = gymnasium.vector.SyncVectorEnv([lambda: gymnasium.make(TASK_ID) for _ in range(a.envs)])
    zeros = np.zeros((a.envs,) + env.action_space.shape)
    native.reset(seed=0)
    sync.reset(seed=0)

    batches = max(1, a.steps // a.envs)

    def vec_steps(v):
        def run(n):
            for _ in range(n):
                v.step(zeros)
        return run

    # rate() counts vector steps per second; each moves every one of the envs.
    nat = rate(vec_steps(native), batches, a.repeats) * a.envs
    syn = rate(vec_steps(sync), batches, a.repeats) * a.envs
    out = {
        "rust_env_steps_per_s": rust["single_env_steps_per_s"],
        "python_env_steps_per_s": py_single,
        "python_over_rust": py_single / rust["single_env_steps_per_s"],
        "native_vec_env_steps_per_s": nat,
        "sync_vector_env_steps_per_s": syn,
        "native_over_sync": nat / syn,
        "envs": a.envs,
    }
    if a.json:
        print(json.dumps(out))
    else:
        print(f"single env: Python {py_single:.0f} env-steps/s vs Rust {rust['single_env_steps_per_s']:.0f} ({out['python_over_rust']:.2f}x)")
        print(f"{a.envs} envs: native vector {nat:.0f} env-steps/s vs SyncVectorEnv {syn:.0f} ({out['native_over_sync']:.2f}x)")


if __name__ == "__main__":
    main()
