#!/usr/bin/env python3
"""RL throughput benchmark: SB3 PPO and sb3-contrib TRPO against `hrigym train ppo|trpo` on the same work.

Each pair trains on hrigym/HandoverR2H-v0 (ee_delta, observation only) with the same settings: 8 envs,
n_steps 256 per env, PPO minibatch 64 and 10 epochs, TRPO's defaults (value minibatch 128, 10
critic passes, CG 15 steps, target KL 0.01), separate policy and value MLPs of 64-64 tanh, running
observation and reward normalisation (SB3: VecNormalize), one libtorch thread, CPU. SB3 steps its
DummyVecEnv of 8 Gymnasium envs (the registered env, through Python); ours steps the native vector
env on 2 threads. Each side runs ROLLOUTS rollouts + updates per repeat; the rate is env steps over
the wall time of the whole run (for ours, the `hrigym train` process including its start-up, which
counts against it). Prints the medians and the ratio (one JSON object with --json).

In the same invocation it measures the ceiling any learner on this machine has: the native vector
env alone (8 envs, 2 threads, the same number of steps, seeded uniform random actions in [-1, 1],
no policy and no update), and SB3's DummyVecEnv alone on the same actions. The first over SB3's
training rate bounds the ratio a Rust learner can reach here (its rollouts step the same physics
and its updates only add time).

Run through scripts/bench_rl.sh, which keeps a venv with Python torch, SB3 2.9.2 and this package
(.venv-bench; the project venv has libtorch only). From the repository root:
    scripts/bench_rl.sh [--rollouts 3] [--repeats 3] [--json]
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time

import gymnasium
import torch

import hrigym  # noqa: F401

TASK = "handover-r2h"
TASK_ID = "hrigym/HandoverR2H-v0"
N_ENVS, N_STEPS, BATCH, EPOCHS = 8, 256, 64, 10
TRPO_BATCH = 128  # sb3-contrib's default value-function minibatch, and ours


def sb3_rate(algo, steps, seed):
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize
    from sb3_contrib import TRPO

    torch.set_num_threads(1)
    venv = VecNormalize(make_vec_env(TASK_ID, n_envs=N_ENVS, seed=seed), norm_obs=True, norm_reward=True)
    common = dict(
        n_steps=N_STEPS,
        policy_kwargs=dict(net_arch=dict(pi=[64, 64], vf=[64, 64])),
        device="cpu",
        seed=seed,
        verbose=0,
    )
    if algo == "ppo":
        model = PPO("MlpPolicy", venv, batch_size=BATCH, n_epochs=EPOCHS, **common)
    else:
        model = TRPO("MlpPolicy", venv, batch_size=TRPO_BATCH, **common)
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    dt = time.perf_counter() - t0
    venv.close()
    return model.num_timesteps / dt


def env_only_rate(native, steps, seed):
    """Env steps/s of the vector env alone on seeded uniform random actions: the native vector env
    on 2 threads (`native`), or SB3's DummyVecEnv of the registered Gymnasium envs."""
    import numpy as np

    if native:
        venv = gymnasium.make_vec(TASK_ID, num_envs=N_ENVS, vectorization_mode="vector_entry_point", threads=2)
        venv.reset(seed=seed)
    else:
        from stable_baselines3.common.env_util import make_vec_env

        venv = make_vec_env(TASK_ID, n_envs=N_ENVS, seed=seed)
        venv.reset()
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1.0, 1.0, size=(steps // N_ENVS, N_ENVS, venv.action_space.shape[-1]))
    t0 = time.perf_counter()
    for a in actions:
        venv.step(a)
    dt = time.perf_counter() - t0
    venv.close()
    return steps / dt


def rust_train(algo, steps, seed, work, learner_extra="", update_extra="", eval_every=0, eval_episodes=0, task_extra=""):
    """Trains `hrigym train ALGO` with the settings above (plus `learner_extra`, `update_extra` and
    `task_extra`, TOML lines of the [learner], [learner.update] and [learner.task_overrides]
    sections; `eval_episodes` evaluation episodes every `eval_every` iterations, none by default);
    returns (run folder, wall s, env steps)."""
    cfg = os.path.join(work, f"{algo}-{seed}.toml")
    update = f"batch_size = {BATCH}\nn_epochs = {EPOCHS}\n" if algo == "ppo" else f"batch_size = {TRPO_BATCH}\n"
    with open(cfg, "w") as f:
        f.write(
            f"[run]\nseed = {seed}\neval_every = {eval_every}\ncheckpoint_every = 1000000\n"
            f"[learner]\ntask = \"{TASK}\"\nn_envs = {N_ENVS}\nthreads = 2\ntotal_steps = {steps}\n"
            f"eval_episodes = {eval_episodes}\nhidden = [64, 64]\nn_steps = {N_STEPS}\n{learner_extra}"
            f"[learner.task_overrides]\n{task_extra}"
            f"[learner.update]\n{update}{update_extra}"
        )
    out = os.path.join(work, f"run-{algo}-{seed}")
    t0 = time.perf_counter()
    subprocess.run(
        ["./target/release/hrigym", "train", algo, "--config", cfg, "--out", out, "--force"],
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    dt = time.perf_counter() - t0
    last = open(os.path.join(out, "metrics.jsonl")).read().splitlines()[-1]
    return out, dt, json.loads(last)["time/env_steps"]


def rust_rate(algo, steps, seed, work):
    _, dt, done = rust_train(algo, steps, seed, work)
    return done / dt


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--rollouts", type=int, default=3)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    steps = a.rollouts * N_ENVS * N_STEPS
    res = {"env": TASK_ID, "steps_per_repeat": steps, "repeats": a.repeats}
    with tempfile.TemporaryDirectory() as work:
        for algo in ("ppo", "trpo"):
            sb3, ours = [], []
            for r in range(a.repeats):
                ours.append(rust_rate(algo, steps, r, work))
                sb3.append(sb3_rate(algo, steps, r))
            res[algo] = {
                "sb3_env_steps_per_s": statistics.median(sb3),
                "hrigym_env_steps_per_s": statistics.median(ours),
                "sb3_runs": sb3,
                "hrigym_runs": ours,
            }
            res[algo]["ratio"] = res[algo]["hrigym_env_steps_per_s"] / res[algo]["sb3_env_steps_per_s"]
        native, dummy = [], []
        for r in range(a.repeats):
            native.append(env_only_rate(True, steps, r))
            dummy.append(env_only_rate(False, steps, r))
        res["env_only"] = {
            "native_vec_env_steps_per_s": statistics.median(native),
            "sb3_dummy_vec_env_steps_per_s": statistics.median(dummy),
            "native_runs": native,
            "sb3_dummy_runs": dummy,
        }
        for algo in ("ppo", "trpo"):
            res[algo]["ceiling_ratio"] = res["env_only"]["native_vec_env_steps_per_s"] / res[algo]["sb3_env_steps_per_s"]
    if a.json:
        print(json.dumps(res, indent=2))
        return
    print(f"{TASK_ID}, {steps} env steps a repeat ({a.rollouts} rollouts of {N_ENVS} x {N_STEPS}), medians of {a.repeats}:")
    for algo, theirs in (("ppo", "SB3 PPO"), ("trpo", "sb3-contrib TRPO")):
        r = res[algo]
        print(
            f"  {algo}: {theirs} {r['sb3_env_steps_per_s']:.0f} env-steps/s, hrigym {r['hrigym_env_steps_per_s']:.0f} env-steps/s, "
            f"ratio {r['ratio']:.2f}x (runs: {[round(x) for x in r['sb3_runs']]} vs {[round(x) for x in r['hrigym_runs']]})"
        )
    e = res["env_only"]
    print(
        f"  env alone (random actions, no learner): native vector env {e['native_vec_env_steps_per_s']:.0f} env-steps/s, "
        f"SB3 DummyVecEnv {e['sb3_dummy_vec_env_steps_per_s']:.0f} (runs: {[round(x) for x in e['native_runs']]} vs "
        f"{[round(x) for x in e['sb3_dummy_runs']]})"
    )
    for algo, theirs in (("ppo", "SB3 PPO"), ("trpo", "sb3-contrib TRPO")):
        print(
            f"  ceiling for {algo}: the native vector env alone is {res[algo]['ceiling_ratio']:.2f}x {theirs}'s training rate "
            f"(a Rust learner adds its policy and update to the same physics)"
        )


if __name__ == "__main__":
    main()
