#!/usr/bin/env python3
"""RL quality parity: SB3 PPO against `hrigym train ppo` at the same step budget, several seeds.

Both train on hrigym/HandoverR2H-v0 (ee_delta, observation only) with the settings of
scripts/bench_rl.py (8 envs, n_steps 256, minibatch 64, 10 epochs, 64-64 tanh policy and value
MLPs, observation and reward normalisation, one torch thread) for `--steps` env steps, seeds
0..N-1, plus `--ent-coef` and `--target-kl` on both sides (SB3's names and meanings: the update's
epochs stop once a minibatch's approximate KL passes 1.5 x target_kl). Each trained policy is
then scored by the same Python loop on the same unseen episode seeds (`--eval-seed` + k, never
used in training; 100 000 by default, 1000 for the seeds `eval-controllers --seed 1000` uses):
its deterministic action (SB3: `predict(..., deterministic=True)` on observations normalised by
the frozen VecNormalize statistics; ours: `hrigym.policies.make("ppo", env, run=...)`, the run's
mean action), success rate and mean undiscounted return. `--controller NAME` scores a scripted
controller (`reactive`) in the same loop first, as the reference (and a check that the loop
replays `eval-controllers`' episodes). For SB3 it also prints the training curve as
scripts/rl_curve.py does for ours: after each rollout the success rate of the last 100 training
episodes, its median over the rollouts within 50 000 steps of each mark.
Prints every run and the medians over seeds (one JSON object with --json).
`--closure latched` trains and scores both on the task with the hand's closure latched (the
task config's `closure`, the Rust learner's `handover_closure`). `--side sb3` trains SB3 only
(when ours was trained and evaluated by `hrigym train` / `eval-controllers` already);
`--jobs N` trains N seeds at once in separate processes; `--save DIR` keeps the SB3 models and
their VecNormalize statistics there. `--load DIR` scores the SB3 models a `--save DIR` kept (seeds
0..N-1) and `--runs RUN...` scores `hrigym train ppo` run folders, both without training.
`--sample` also scores every policy with actions drawn from its Gaussian (as its training
rollouts act: SB3's `predict(deterministic=False)` with torch seeded by each episode's seed; ours
`policies.make(..., sample=True)`, its generator seeded by the reset seed), besides the mean.
Run through scripts/bench_rl_parity.sh (the .venv-bench venv with Python torch and SB3).
"""
import argparse
import concurrent.futures
import json
import multiprocessing
import os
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
from rl_curve import MARKS, near  # noqa: E402  (the marks and windows the README's curves use)

TASK_ID, N_ENVS, N_STEPS, BATCH, EPOCHS = bench_rl.TASK_ID, bench_rl.N_ENVS, bench_rl.N_STEPS, bench_rl.BATCH, bench_rl.EPOCHS


def score(act, a, env=None, reset=None):
    """Success rate and mean return of `act(obs) -> action` on seeds a.eval_seed.. (a.episodes),
    stepping `env` (a new one when None; a scripted controller reads the env it is bound to);
    `reset(seed)`, where given, is called before each episode."""
    env = env or gymnasium.make(TASK_ID, closure=a.closure)
    wins, returns = 0, []
    for k in range(a.episodes):
        if reset:
            reset(a.eval_seed + k)
        obs, _ = env.reset(seed=a.eval_seed + k)
        done, ret, info = False, 0.0, {}
        while not done:
            obs, r, term, trunc, info = env.step(act(obs))
            ret += r
            done = term or trunc
        wins += bool(info.get("success"))
        returns.append(ret)
    env.close()
    return wins / a.episodes, float(np.mean(returns))


def score_controller(name, a):
    env = gymnasium.make(TASK_ID, closure=a.closure)
    policy = policies.make(name, env)
    success, ret = score(lambda obs: policy.predict(obs)[0], a, env)
    return {"success": success, "return": ret}


def curve(points):
    """(env steps, success rate of the last 100 training episodes) per rollout -> median per mark."""
    out = {}
    for m in MARKS:
        w = [s for _, s in near(points, lambda p: p[0], m)]
        if w:
            out[f"{m:g}M"] = {"median": statistics.median(w), "min": min(w), "max": max(w), "rollouts": len(w)}
    return out


def sb3_run(seed, a):
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    class Successes(BaseCallback):
        """Records, after each rollout, the success rate of the last 100 finished training episodes."""

        def __init__(self):
            super().__init__()
            self.ends, self.points = [], []

        def _on_step(self):
            for done, info in zip(self.locals["dones"], self.locals["infos"]):
                if done:
                    self.ends.append(bool(info.get("success")))
            return True

        def _on_rollout_end(self):
            if self.ends:
                last = self.ends[-100:]
                self.points.append((self.num_timesteps, sum(last) / len(last)))

    torch.set_num_threads(1)
    venv = VecNormalize(make_vec_env(TASK_ID, n_envs=N_ENVS, seed=seed, env_kwargs=dict(closure=a.closure)), norm_obs=True, norm_reward=True)
    model = PPO(
        "MlpPolicy", venv, n_steps=N_STEPS, batch_size=BATCH, n_epochs=EPOCHS, ent_coef=a.ent_coef, target_kl=a.target_kl,
        policy_kwargs=dict(net_arch=dict(pi=[64, 64], vf=[64, 64])), device="cpu", seed=seed, verbose=0,
    )
    cb = Successes()
    t0 = time.perf_counter()
    model.learn(total_timesteps=a.steps, callback=cb)
    wall = time.perf_counter() - t0
    venv.training = False
    out = {"seed": seed, "train_s": wall, "env_steps": model.num_timesteps,
           "rollout_success": curve(cb.points), "rollouts_with_success": sum(s > 0 for _, s in cb.points)}
    if a.save:
        os.makedirs(a.save, exist_ok=True)
        stem = os.path.join(a.save, f"sb3-ppo-seed{seed}")
        model.save(stem + ".tmp.zip")  # then renamed: nothing half-written under the final name
        os.replace(stem + ".tmp.zip", stem + ".zip")
        venv.save(stem + "-vecnormalize.tmp.pkl")
        os.replace(stem + "-vecnormalize.tmp.pkl", stem + "-vecnormalize.pkl")
    out.update(sb3_score(model, venv, a))
    venv.close()
    return out


def modes(a, one_mode):
    """The result keys of `one_mode(sampled) -> (success, return)` for the mean action
    (`success`, `return`) and, with --sample, the sampled one (`sampled_success`, ...)."""
    out = {}
    for sampled in (False, True) if a.sample else (False,):
        success, ret = one_mode(sampled)
        key = "sampled_" if sampled else ""
        out.update({f"{key}success": success, f"{key}return": ret})
    return out


def sb3_score(model, venv, a):
    """A trained SB3 model's scores with its frozen VecNormalize statistics `venv`: the mean action's
    and, with --sample, the sampled action's."""
    def one_mode(sampled):
        act = lambda obs: model.predict(venv.normalize_obs(obs), deterministic=not sampled)[0]
        return score(act, a, reset=torch.manual_seed)

    return {"std": float(torch.exp(model.policy.log_std.detach()).mean()), **modes(a, one_mode)}


def sb3_load(seed, a):
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    torch.set_num_threads(1)
    stem = os.path.join(a.load, f"sb3-ppo-seed{seed}")
    venv = VecNormalize.load(stem + "-vecnormalize.pkl", make_vec_env(TASK_ID, n_envs=1, env_kwargs=dict(closure=a.closure)))
    venv.training = False
    model = PPO.load(stem + ".zip", device="cpu")
    out = {"seed": seed, "model": stem + ".zip"}
    out.update(sb3_score(model, venv, a))
    venv.close()
    return out


def rust_score(run, a):
    """A `hrigym train ppo` run's scores in the same loop: the mean action's and, with --sample,
    the sampled action's."""
    def one_mode(sampled):
        env = gymnasium.make(TASK_ID, closure=a.closure)
        policy = policies.make("ppo", env, run=run, sample=sampled)
        return score(lambda obs: policy.predict(obs)[0], a, env)

    return modes(a, one_mode)


def rust_run(seed, a, work):
    if a.runs:
        return {"seed": seed, "run": a.runs[seed], **rust_score(a.runs[seed], a)}
    update = "".join(f"{k} = {v}\n" for k, v in (("ent_coef", a.ent_coef), ("target_kl", a.target_kl)) if v)
    out, wall, done = bench_rl.rust_train("ppo", a.steps, seed, work, f'handover_closure = "{a.closure}"\n', update)
    return {"seed": seed, "train_s": wall, "env_steps": done, **rust_score(out, a)}


def one(side, seed, a, work):
    if side == "sb3":
        return side, sb3_load(seed, a) if a.load else sb3_run(seed, a)
    return side, rust_run(seed, a, work)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=100_352, help="env steps per run (a multiple of 8 x 256)")
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--episodes", type=int, default=30, help="evaluation episodes per trained policy")
    p.add_argument("--eval-seed", type=int, default=100_000, help="seed of the first evaluation episode")
    p.add_argument("--closure", choices=("continuous", "latched"), default="continuous",
                   help="the hand closure of the task (both learners)")
    p.add_argument("--ent-coef", type=float, default=0.0, help="entropy bonus (both learners)")
    p.add_argument("--target-kl", type=float, default=None, help="KL early stop (both learners; none by default)")
    p.add_argument("--side", choices=("both", "sb3", "hrigym"), default="both")
    p.add_argument("--controller", action="append", default=[], help="scripted controller scored in the same loop")
    p.add_argument("--jobs", type=int, default=1, help="runs trained at once, each in its own process")
    p.add_argument("--save", help="folder for the SB3 models and VecNormalize statistics")
    p.add_argument("--load", help="score the SB3 models --save kept in this folder instead of training SB3")
    p.add_argument("--runs", nargs="+", default=[], help="score these hrigym ppo run folders instead of training ours")
    p.add_argument("--sample", action="store_true", help="also score the actions sampled from each Gaussian")
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    if a.steps <= 0 or a.seeds <= 0 or a.episodes <= 0 or a.jobs <= 0:
        p.error("--steps, --seeds, --episodes and --jobs must be positive")
    if a.target_kl is not None and not a.target_kl > 0:
        p.error(f"--target-kl must be above 0, got {a.target_kl}")
    if a.runs:
        a.seeds = len(a.runs)
    sides = ("sb3", "hrigym") if a.side == "both" else (a.side,)
    for side, given in (("sb3", a.load), ("hrigym", a.runs)):
        if given and side not in sides:
            p.error(f"--side {a.side} leaves out {side}, whose policies --{'load' if side == 'sb3' else 'runs'} names")
    if a.load and a.save:
        p.error("--load scores saved models; --save is for models trained here")
    for r in a.runs:
        if not os.path.isfile(os.path.join(r, "config.toml")):
            p.error(f"--runs: {r} is not a run folder (no config.toml)")
    if a.load:
        for seed in range(a.seeds):
            stem = os.path.join(a.load, f"sb3-ppo-seed{seed}")
            for f in (stem + ".zip", stem + "-vecnormalize.pkl"):
                if not os.path.isfile(f):
                    p.error(f"--load: {f} is missing (--seeds {a.seeds} needs seeds 0..{a.seeds - 1})")
    res = {"env": TASK_ID, "closure": a.closure, "steps": a.steps, "seeds": a.seeds, "episodes": a.episodes,
           "eval_seed": a.eval_seed, "ent_coef": a.ent_coef, "target_kl": a.target_kl,
           "controllers": {n: score_controller(n, a) for n in a.controller}}
    for n, r in res["controllers"].items():
        print(f"{n} (scripted, privileged) in the same loop: {r}", flush=True)
    with tempfile.TemporaryDirectory() as work:
        jobs = [(side, seed) for seed in range(a.seeds) for side in sides]
        done = {}
        ctx = multiprocessing.get_context("spawn")  # each run starts its own torch, one thread each
        with concurrent.futures.ProcessPoolExecutor(a.jobs, mp_context=ctx) as pool:
            futures = [pool.submit(one, side, seed, a, work) for side, seed in jobs]
            for f in concurrent.futures.as_completed(futures):
                side, r = f.result()
                done[(side, r["seed"])] = r
                print(f"seed {r['seed']} {side}: {r}", flush=True)
    for side in sides:
        res[side] = [done[(side, s)] for s in range(a.seeds)]
        keys = [k for k in ("success", "return", "sampled_success", "sampled_return", "train_s") if k in res[side][0]]
        res[f"{side}_median"] = {k: statistics.median(r[k] for r in res[side]) for k in keys}
    if a.json:
        print(json.dumps(res, indent=2))
        return
    trains = ("sb3" in sides and not a.load) or ("hrigym" in sides and not a.runs)
    budget = f"{a.steps} env steps" if trains else "policies trained elsewhere"
    print(f"{TASK_ID} (closure {a.closure}, ent_coef {a.ent_coef}, target_kl {a.target_kl}), {budget}, "
          f"{a.seeds} seeds, {a.episodes} evaluation episodes each (seeds from {a.eval_seed}), medians:")
    for side, name in (("sb3", "SB3 PPO"), ("hrigym", "hrigym PPO")):
        if side in sides:
            m = res[f"{side}_median"]
            line = f"  {name}: success {m['success']:.3f}, return {m['return']:.2f}"
            if "sampled_success" in m:
                line += f"; sampled actions: success {m['sampled_success']:.3f}, return {m['sampled_return']:.2f}"
            if "train_s" in m:
                line += f", training {m['train_s']:.0f} s"
            print(line)


if __name__ == "__main__":
    main()
