#!/usr/bin/env python3
"""TRPO update benchmark (issue: InfoGAIL with TRPO): one TRPO update of ours against sb3-contrib's.

Both sides update on a batch of 2000 transitions with 15-dim observations and 3-dim actions (the
grasp MDP's sizes), separate 64-64 tanh policy and value networks, 10 conjugate-gradient iterations,
up to 10 line-search tries, and one value step on the whole batch (n_critic_updates 1, batch_size
2000), one torch thread, CPU. Ours is `hrigym bench trpo --json` (rl::trpo::Trpo on a synthetic
batch); sb3-contrib's is `TRPO.train()` on a rollout buffer filled once from a dummy env of the
same spaces (the buffer keeps its data between calls, so every call updates on the same batch).
Prints the medians of REPEATS updates and the ratio (one JSON object with --json). `hrigym` keeps
large freed blocks in glibc's heap (src/main.rs, `tune_allocator`); so that the ratio is not only
that, sb3-contrib is also timed in a second process with the same settings through glibc's
environment variables (MALLOC_MMAP_THRESHOLD_, MALLOC_TRIM_THRESHOLD_, MALLOC_TOP_PAD_).

Run through scripts/bench_trpo.sh (it keeps .venv-bench, the venv with Python torch and
sb3-contrib that scripts/bench_rl.sh also uses). From the repository root:
    scripts/bench_trpo.sh [--repeats 20] [--json]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import gymnasium
import numpy as np
import torch

BATCH, OBS, ACT, CG = 2000, 15, 3, 10


class Dummy(gymnasium.Env):
    """An env of the grasp MDP's spaces with random transitions (only the update is timed)."""

    observation_space = gymnasium.spaces.Box(-1.0, 1.0, (OBS,), np.float32)
    action_space = gymnasium.spaces.Box(-1.0, 1.0, (ACT,), np.float32)

    def __init__(self):
        self.rng = np.random.default_rng(0)
        self.t = 0

    def reset(self, seed=None, options=None):
        self.t = 0
        return self.rng.standard_normal(OBS).astype(np.float32), {}

    def step(self, action):
        self.t += 1
        obs = self.rng.standard_normal(OBS).astype(np.float32)
        return obs, float(self.rng.standard_normal()), False, self.t >= 40, {}


def sb3_update_ms(repeats):
    from sb3_contrib import TRPO

    torch.set_num_threads(1)
    model = TRPO(
        "MlpPolicy",
        Dummy(),
        n_steps=BATCH,
        batch_size=BATCH,
        n_critic_updates=1,
        cg_max_steps=CG,
        line_search_max_iter=10,
        policy_kwargs=dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=torch.nn.Tanh),
        device="cpu",
        seed=0,
        verbose=0,
    )
    model.learn(total_timesteps=BATCH)  # fills the buffer (and updates once: the warm-up)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        model.train()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times), times


def ours_update_ms(repeats):
    out = subprocess.run(
        ["target/release/hrigym", "bench", "trpo", "--json", "--repeats", str(repeats), "--steps", str(BATCH)],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


TUNED = {"MALLOC_MMAP_THRESHOLD_": str(256 << 20), "MALLOC_TRIM_THRESHOLD_": str(512 << 20), "MALLOC_TOP_PAD_": str(64 << 20)}


def sb3_tuned_ms(repeats):
    out = subprocess.run(
        [sys.executable, __file__, "--sb3-only", "--repeats", str(repeats)],
        check=True,
        capture_output=True,
        text=True,
        env={**os.environ, **TUNED},
    )
    return json.loads(out.stdout.strip().splitlines()[-1])["sb3_contrib_update_ms_median"]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=20)
    p.add_argument("--json", action="store_true")
    p.add_argument("--sb3-only", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.sb3_only:
        print(json.dumps({"sb3_contrib_update_ms_median": sb3_update_ms(a.repeats)[0]}))
        return
    ours = ours_update_ms(a.repeats)
    sb3_med, sb3_all = sb3_update_ms(a.repeats)
    tuned = sb3_tuned_ms(a.repeats)
    res = {
        "batch": BATCH,
        "cg_iterations": CG,
        "ours_update_ms_median": ours["update_ms_median"],
        "sb3_contrib_update_ms_median": sb3_med,
        "speedup": sb3_med / ours["update_ms_median"],
        "sb3_contrib_same_allocator_ms_median": tuned,
        "speedup_same_allocator": tuned / ours["update_ms_median"],
        "ours_update_ms_all": ours["update_ms_all"],
        "sb3_contrib_update_ms_all": sb3_all,
        "repeats": a.repeats,
    }
    if a.json:
        print(json.dumps(res))
    else:
        print(f"TRPO update, batch {BATCH}, 64-64 policy and value, CG {CG}, one thread (median of {a.repeats})")
        print(f"  hrigym (tch)        {res['ours_update_ms_median']:8.2f} ms")
        print(f"  sb3-contrib (torch) {sb3_med:8.2f} ms")
        print(f"  speed-up            {res['speedup']:8.2f}x")
        print(f"  sb3-contrib, same allocator settings {tuned:8.2f} ms ({res['speedup_same_allocator']:.2f}x)")


if __name__ == "__main__":
    main()
