"""Soak benchmark (not a test): 10^6 env steps over every task with random actions and resets,
resident memory sampled every 10^4 steps; prints the fitted slope and the growth over the run.

    .venv/bin/python scripts/soak.py [--steps 1000000] [--every 10000] [--json]

Every `--every` steps the next task's env is used, so all three tasks run throughout. The slope
is fitted after the first 10 % of samples (allocator warm-up) and reported as the RSS growth
over the whole run relative to the RSS at the start of the fit (target: flat within 1 %).
"""

from __future__ import annotations

import argparse
import json
import time

import gymnasium
import numpy as np

import hrigym


def rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2**20


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=1_000_000)
    ap.add_argument("--every", type=int, default=10_000)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    envs = [gymnasium.make(spec["gym_id"]) for spec in hrigym.TASK_SPECS.values()]
    rng = np.random.default_rng(0)
    for i, e in enumerate(envs):
        e.reset(seed=i)
        e.action_space.seed(i)
    samples, episodes = [], 0
    t0 = time.perf_counter()
    for step in range(args.steps):
        env = envs[(step // args.every) % len(envs)]
        _, _, terminated, truncated, _ = env.step(rng.uniform(-1, 1, env.action_space.shape))
        if terminated or truncated:
            env.reset()
            episodes += 1
        if step % args.every == 0:
            samples.append((step, rss_mb()))
    wall = time.perf_counter() - t0
    start = max(1, len(samples) // 10)
    x = np.array([s for s, _ in samples[start:]], dtype=float)
    y = np.array([m for _, m in samples[start:]])
    slope, intercept = np.polyfit(x, y, 1)
    growth = slope * (x[-1] - x[0])
    out = {
        "steps": args.steps,
        "episodes": episodes,
        "wall_s": round(wall, 1),
        "steps_per_s": round(args.steps / wall, 1),
        "rss_start_mb": round(y[0], 1),
        "rss_end_mb": round(y[-1], 1),
        "slope_mb_per_1e5_steps": round(slope * 1e5, 4),
        "fitted_growth_percent": round(100 * growth / intercept, 3),
    }
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k:>26}: {v}")


if __name__ == "__main__":
    main()
