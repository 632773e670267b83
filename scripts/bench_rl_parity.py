#!/usr/bin/env python3
"""RL quality parity: SB3 PPO against `hrigym train ppo` at the same step budget, several seeds.

Both train on hrigym/HandoverR2H-v0 (ee_delta, observation only) with the settings of
scripts/bench_rl.py (8 envs, n_steps 256, minibatch 64, 10 epochs, 64-64 tanh policy and value
MLPs, observation and reward normalisation, one torch thread) for `--steps` env steps, seeds
0..N-1. Each trained policy is then scored by the same Python loop on the same unseen episode
seeds (100 000 + k, never used in training): its deterministic action (SB3: `predict(...,
deterministic=True)` on observations normalised by the frozen VecNormalize statistics; ours:
`hrigym.policies.make("ppo", env, run=...)`, the run's mean action), success rate and mean
undiscounted return. Prints every run and the medians over seeds (one JSON object with --json).
`--closure latched` trains and scores both on the task with the hand's closure latched (the
task config's `closure`, the Rust learner's `handover_closure`).
Run through scripts/bench_rl_parity.sh (the .venv-bench venv with Python torch and SB3).
"""
import argparse
import json
import pathlib
import statistics
import sys
import tempfile
import time

import gymnasium
import numpy as np
import torch

import hrigym  # noqa: F401
from hrigym import policies

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import bench_rl  # noqa: E402  (the throughput benchmark's settings and its Rust trainer)

TASK_ID, N_ENVS, N_STEPS, BATCH, EPOCHS = bench_rl.TASK_ID, bench_rl.N_ENVS, bench_rl.N_STEPS, bench_rl.BATCH, bench_rl.EPOCHS


def score(act, episodes, closure):
    """Success rate and mean return of `act(obs) -> action` on seeds 100000..100000+episodes-1."""
    env = gymnasium.make(TASK_ID, closure=closure)
    wins, returns = 0, []
    for k in range(episodes):
        obs, _ = env.reset(seed=100_000 + k)
        done, ret, info = False, 0.0, {}
        while not done:
            obs, r, term, trunc, info = env.step(act(obs))
            ret += r
            done = term or trunc
        wins += bool(info.get("success"))
        returns.append(ret)
    env.close()
    return wins / episodes, float(np.mean(returns))


def sb3_run(steps, seed, episodes, closure):
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    torch.set_num_threads(1)
    venv = VecNormalize(make_vec_env(TASK_ID, n_envs=N_ENVS, seed=seed, env_kwargs=dict(closure=closure)), norm_obs=True, norm_reward=True)
    model = PPO(
        "MlpPolicy", venv, n_steps=N_STEPS, batch_size=BATCH, n_epochs=EPOCHS,
        policy_kwargs=dict(net_arch=dict(pi=[64, 64], vf=[64, 64])), device="cpu", seed=seed, verbose=0,
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    wall = time.perf_counter() - t0
    venv.training = False
    act = lambda obs: model.predict(venv.normalize_obs(obs), deterministic=True)[0]
    success, ret = score(act, episodes, closure)
    venv.close()
    return {"success": success, "return": ret, "train_s": wall, "env_steps": model.num_timesteps}


def rust_run(steps, seed, episodes, work, closure):
    out, wall, done = bench_rl.rust_train("ppo", steps, seed, work, f'handover_closure = "{closure}"\n')
    env = gymnasium.make(TASK_ID, closure=closure)
    policy = policies.make("ppo", env, run=out)
    success, ret = score(lambda obs: policy.predict(obs)[0], episodes, closure)
    env.close()
    return {"success": success, "return": ret, "train_s": wall, "env_steps": done}


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--steps", type=int, default=100_352, help="env steps per run (a multiple of 8 x 256)")
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--episodes", type=int, default=30, help="evaluation episodes per trained policy")
    p.add_argument("--closure", choices=("continuous", "latched"), default="continuous",
                   help="the hand closure of the task (both learners)")
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    res = {"env": TASK_ID, "closure": a.closure, "steps": a.steps, "seeds": a.seeds, "episodes": a.episodes, "sb3": [], "hrigym": []}
    with tempfile.TemporaryDirectory() as work:
        for seed in range(a.seeds):
            res["hrigym"].append(rust_run(a.steps, seed, a.episodes, work, a.closure))
            print(f"seed {seed} hrigym: {res['hrigym'][-1]}", flush=True)
            res["sb3"].append(sb3_run(a.steps, seed, a.episodes, a.closure))
            print(f"seed {seed} sb3: {res['sb3'][-1]}", flush=True)
    for side in ("sb3", "hrigym"):
        res[f"{side}_median"] = {k: statistics.median(r[k] for r in res[side]) for k in ("success", "return", "train_s")}
    if a.json:
        print(json.dumps(res, indent=2))
        return
    print(f"{TASK_ID} (closure {a.closure}), {a.steps} env steps, {a.seeds} seeds, {a.episodes} evaluation episodes each (seeds from 100000), medians:")
    for side, name in (("sb3", "SB3 PPO"), ("hrigym", "hrigym PPO")):
        m = res[f"{side}_median"]
        print(f"  {name}: success {m['success']:.3f}, return {m['return']:.2f}, training {m['train_s']:.0f} s")


if __name__ == "__main__":
    main()
