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
task config's `closure`, the Rust learner's `task_overrides.closure`). `--side sb3` trains SB3 only
(when ours was trained and evaluated by `hrigym train` / `eval-controllers` already);
`--jobs N` trains N seeds at once in separate processes; `--save DIR` keeps the SB3 models and
their VecNormalize statistics there. `--load DIR` scores the SB3 models a `--save DIR` kept (seeds
0..N-1; `--first-seed F` makes the seeds F..F+N-1, trained or loaded) and `--runs RUN...` scores
`hrigym train ppo` run folders, both without training.
`--sample` also scores every policy with actions drawn from its Gaussian (as its training
rollouts act: SB3's `predict(deterministic=False)` with torch seeded by each episode's seed; ours
`policies.make(..., sample=True)`, its generator seeded by the reset seed), besides the mean.
`--keep-best` makes SB3 keep its best evaluation as `hrigym train` keeps `RUN/best/` (the
counterpart of SB3's `EvalCallback(best_model_save_path=...)`, with our schedule and ranking):
after every `--best-every`-th update (25, `[run] eval_every` of ppo_r2h_latched.toml) and after
the last, the mean action is scored on the `--best-episodes` validation episodes from seed 5000 (20:
seeds 5000-5019, ours' `eval_episodes` and `eval_seed`; never the test seeds) with the observation statistics of that
moment, and a policy ranking strictly above the best so far (success rate, then mean return)
replaces it. The kept policy and its statistics are then scored as `best`. `--save` keeps it as
`sb3-ppo-seed{S}-best.zip`, its statistics and a `-best.json` naming the iteration, which
`--load --keep-best` scores; `--runs --keep-best` scores each RUN/best, and a run of ours
trained here evaluates on the same schedule. The validation episodes step an env of their own
and draw nothing at random, so the training run is the one without `--keep-best`.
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
import tomllib

import gymnasium
import numpy as np
import torch

import hrigym  # noqa: F401
from hrigym import policies

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import bench_rl  # noqa: E402  (the throughput benchmark's settings and its Rust trainer)
from rl_curve import MARKS, near  # noqa: E402  (the marks and windows the reports' curves use)

TASK_ID, N_ENVS, N_STEPS, BATCH, EPOCHS = bench_rl.TASK_ID, bench_rl.N_ENVS, bench_rl.N_STEPS, bench_rl.BATCH, bench_rl.EPOCHS
# --keep-best's validation: the on-policy learners' default `eval_episodes` (--best-episodes) and
# `eval_seed`, on which `RUN/best/` is chosen (its schedule, `[run] eval_every`, is --best-every).
BEST_EPISODES, BEST_SEED = 20, 5000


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
    import copy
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

    class KeepBest(BaseCallback):
        """`--keep-best`: after every `--best-every`-th update, scores the mean action on the
        validation seeds and keeps the best-ranked policy and observation statistics in memory."""

        def __init__(self):
            super().__init__()
            self.updates = -1  # _on_rollout_start runs before the first rollout and after each update
            self.best = None

        def _on_step(self):
            return True

        def _on_rollout_start(self):
            self.updates += 1
            if self.updates > 0 and self.updates % a.best_every == 0:
                self.offer(self.updates)

        def offer(self, iteration):
            venv = self.model.get_env()
            val = argparse.Namespace(**{**vars(a), "eval_seed": BEST_SEED, "episodes": a.best_episodes})
            success, ret = score(lambda obs: self.model.predict(venv.normalize_obs(obs), deterministic=True)[0], val)
            # (success, return) tuples compare as ours ranks (`Learner::SELECT_BY` of ppo)
            if self.best is None or (success, ret) > self.best["values"]:
                self.best = {"iteration": iteration, "values": (success, ret),
                             "policy": copy.deepcopy(self.model.policy.state_dict()), "obs_rms": copy.deepcopy(venv.obs_rms)}

    torch.set_num_threads(1)
    venv = VecNormalize(make_vec_env(TASK_ID, n_envs=N_ENVS, seed=seed, env_kwargs=dict(closure=a.closure)), norm_obs=True, norm_reward=True)
    model = PPO(
        "MlpPolicy", venv, n_steps=N_STEPS, batch_size=BATCH, n_epochs=EPOCHS, ent_coef=a.ent_coef, target_kl=a.target_kl,
        policy_kwargs=dict(net_arch=dict(pi=[64, 64], vf=[64, 64])), device="cpu", seed=seed, verbose=0,
    )
    cb, keep = Successes(), KeepBest() if a.keep_best else None
    t0 = time.perf_counter()
    model.learn(total_timesteps=a.steps, callback=[cb, keep] if keep else cb)
    wall = time.perf_counter() - t0
    if keep:  # ours evaluates after the last update too
        keep.offer(model.num_timesteps // (N_ENVS * N_STEPS))
    venv.training = False
    out = {"seed": seed, "train_s": wall, "env_steps": model.num_timesteps,
           "rollout_success": curve(cb.points), "rollouts_with_success": sum(s > 0 for _, s in cb.points)}
    stem = os.path.join(a.save, f"sb3-ppo-seed{seed}") if a.save else None
    if stem:
        sb3_save(model, venv, stem)
    out.update(sb3_score(model, venv, a))
    if keep:
        b = keep.best
        model.policy.load_state_dict(b["policy"])
        venv.obs_rms = b["obs_rms"]
        kept = {"iteration": b["iteration"], "env_steps": b["iteration"] * N_ENVS * N_STEPS,
                "validation": {"success": b["values"][0], "return": b["values"][1], "episodes": a.best_episodes}}
        if stem:
            sb3_save(model, venv, stem + "-best")
            with open(stem + "-best.tmp.json", "w") as f:
                json.dump(kept, f)
            os.replace(stem + "-best.tmp.json", stem + "-best.json")
        out["best"] = {**kept, **sb3_score(model, venv, a)}
    venv.close()
    return out


def sb3_save(model, venv, stem):
    """Saves `model` as STEM.zip and its VecNormalize statistics as STEM-vecnormalize.pkl, each
    written under a temporary name and renamed: nothing half-written under the final name."""
    os.makedirs(os.path.dirname(stem), exist_ok=True)
    model.save(stem + ".tmp.zip")
    os.replace(stem + ".tmp.zip", stem + ".zip")
    venv.save(stem + "-vecnormalize.tmp.pkl")
    os.replace(stem + "-vecnormalize.tmp.pkl", stem + "-vecnormalize.pkl")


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
    def scored(stem):  # the model sb3_save kept under STEM, with its statistics
        venv = VecNormalize.load(stem + "-vecnormalize.pkl", make_vec_env(TASK_ID, n_envs=1, env_kwargs=dict(closure=a.closure)))
        venv.training = False
        out = {"model": stem + ".zip", **sb3_score(PPO.load(stem + ".zip", device="cpu"), venv, a)}
        venv.close()
        return out

    stem = os.path.join(a.load, f"sb3-ppo-seed{seed}")
    out = {"seed": seed, **scored(stem)}
    if a.keep_best:
        out["best"] = {**json.load(open(stem + "-best.json")), **scored(stem + "-best")}
    return out


def rust_score(run, a):
    """A `hrigym train ppo` run's scores in the same loop: the mean action's and, with --sample,
    the sampled action's."""
    def one_mode(sampled):
        env = gymnasium.make(TASK_ID, closure=a.closure)
        policy = policies.make("ppo", env, run=run, sample=sampled)
        return score(lambda obs: policy.predict(obs)[0], a, env)

    return modes(a, one_mode)


def rust_best(run, a):
    """With --keep-best, the scores of RUN/best/ and which evaluation it kept."""
    if not a.keep_best:
        return {}
    best = os.path.join(run, "best")
    sel = json.load(open(os.path.join(best, "selection.json")))
    values = dict(zip(sel["select_by"], sel["values"]))
    with open(os.path.join(run, "config.toml"), "rb") as f:
        episodes = tomllib.load(f)["learner"]["eval_episodes"]  # the resolved config names every field
    return {"best": {"iteration": sel["iteration"], "env_steps": sel["iteration"] * N_ENVS * N_STEPS,
                     "validation": {"success": values["eval/success_rate"], "return": values["eval/return"],
                                    "episodes": episodes},
                     **rust_score(best, a)}}


def rust_run(seed, a, work):
    if a.runs:
        return {"seed": seed, "run": a.runs[seed], **rust_score(a.runs[seed], a), **rust_best(a.runs[seed], a)}
    update = "".join(f"{k} = {v}\n" for k, v in (("ent_coef", a.ent_coef), ("target_kl", a.target_kl)) if v)
    evals = dict(eval_every=a.best_every, eval_episodes=a.best_episodes) if a.keep_best else {}
    out, wall, done = bench_rl.rust_train("ppo", a.steps, seed, work, "", update, task_extra=f'closure = "{a.closure}"\n', **evals)
    return {"seed": seed, "train_s": wall, "env_steps": done, **rust_score(out, a), **rust_best(out, a)}


def one(side, seed, a, work):
    if side == "sb3":
        return side, sb3_load(seed, a) if a.load else sb3_run(seed, a)
    return side, rust_run(seed, a, work)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=100_352, help="env steps per run (a multiple of 8 x 256)")
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--first-seed", type=int, default=0,
                   help="the runs are seeds FIRST..FIRST+N-1 (trained or, with --load, loaded); not with --runs")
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
    p.add_argument("--keep-best", action="store_true",
                   help="also score each run's best evaluation on the validation seeds (SB3: kept by a callback; ours: RUN/best)")
    p.add_argument("--best-every", type=int, default=25,
                   help="--keep-best's evaluation every N updates (assets/configs/ppo_r2h_latched.toml's eval_every)")
    p.add_argument("--best-episodes", type=int, default=BEST_EPISODES,
                   help="--keep-best's validation episodes, from seed 5000 (ours' eval_episodes: 20, or 100 in "
                        "reports/configs/2026-12-22-rl-handover-r2h/ppo_r2h_latched_eval100.toml)")
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    if min(a.steps, a.seeds, a.episodes, a.jobs, a.best_every, a.best_episodes) <= 0:
        p.error("--steps, --seeds, --episodes, --jobs, --best-every and --best-episodes must be positive")
    if a.target_kl is not None and not a.target_kl > 0:
        p.error(f"--target-kl must be above 0, got {a.target_kl}")
    if a.first_seed < 0:
        p.error(f"--first-seed must be 0 or above, got {a.first_seed}")
    if a.runs and a.first_seed:
        p.error("--runs numbers its runs 0..N-1 in the order given; --first-seed is for SB3's seeds")
    if a.runs:
        a.seeds = len(a.runs)
    seeds = range(a.first_seed, a.first_seed + a.seeds)
    sides = ("sb3", "hrigym") if a.side == "both" else (a.side,)
    for side, given in (("sb3", a.load), ("hrigym", a.runs)):
        if given and side not in sides:
            p.error(f"--side {a.side} leaves out {side}, whose policies --{'load' if side == 'sb3' else 'runs'} names")
    if a.load and a.save:
        p.error("--load scores saved models; --save is for models trained here")
    for r in a.runs:
        if not os.path.isfile(os.path.join(r, "config.toml")):
            p.error(f"--runs: {r} is not a run folder (no config.toml)")
    for r in a.runs if a.keep_best else ():
        if not os.path.isfile(os.path.join(r, "best", "selection.json")):
            p.error(f"--keep-best: {r} kept no best evaluation ({os.path.join(r, 'best', 'selection.json')} is missing)")
    if a.load:
        for seed in seeds:
            stem = os.path.join(a.load, f"sb3-ppo-seed{seed}")
            kept = (stem + "-best.zip", stem + "-best-vecnormalize.pkl", stem + "-best.json") if a.keep_best else ()
            for f in (stem + ".zip", stem + "-vecnormalize.pkl", *kept):
                if not os.path.isfile(f):
                    p.error(f"--load: {f} is missing (--first-seed {a.first_seed} --seeds {a.seeds} needs seeds {seeds[0]}..{seeds[-1]})")
    res = {"env": TASK_ID, "closure": a.closure, "steps": a.steps, "seeds": a.seeds, "first_seed": a.first_seed, "episodes": a.episodes,
           "eval_seed": a.eval_seed, "ent_coef": a.ent_coef, "target_kl": a.target_kl,
           "controllers": {n: score_controller(n, a) for n in a.controller}}
    for n, r in res["controllers"].items():
        print(f"{n} (scripted, privileged) in the same loop: {r}", flush=True)
    with tempfile.TemporaryDirectory() as work:
        jobs = [(side, seed) for seed in seeds for side in sides]
        done = {}
        ctx = multiprocessing.get_context("spawn")  # each run starts its own torch, one thread each
        with concurrent.futures.ProcessPoolExecutor(a.jobs, mp_context=ctx) as pool:
            futures = [pool.submit(one, side, seed, a, work) for side, seed in jobs]
            for f in concurrent.futures.as_completed(futures):
                side, r = f.result()
                done[(side, r["seed"])] = r
                print(f"seed {r['seed']} {side}: {r}", flush=True)
    for side in sides:
        res[side] = [done[(side, s)] for s in seeds]
        keys = [k for k in ("success", "return", "sampled_success", "sampled_return", "train_s") if k in res[side][0]]
        res[f"{side}_median"] = {k: statistics.median(r[k] for r in res[side]) for k in keys}
        if a.keep_best:
            kb = [k for k in ("success", "return", "sampled_success", "sampled_return") if k in res[side][0]["best"]]
            res[f"{side}_best_median"] = {k: statistics.median(r["best"][k] for r in res[side]) for k in kb}
    if a.json:
        print(json.dumps(res, indent=2))
        return
    trains = ("sb3" in sides and not a.load) or ("hrigym" in sides and not a.runs)
    budget = f"{a.steps} env steps" if trains else "policies trained elsewhere"
    print(f"{TASK_ID} (closure {a.closure}, ent_coef {a.ent_coef}, target_kl {a.target_kl}), {budget}, "
          f"seeds {seeds[0]}-{seeds[-1]}, {a.episodes} evaluation episodes each (seeds from {a.eval_seed}), medians:")
    for side, name in (("sb3", "SB3 PPO"), ("hrigym", "hrigym PPO")):
        if side in sides:
            m = res[f"{side}_median"]
            line = f"  {name}: success {m['success']:.3f}, return {m['return']:.2f}"
            if "sampled_success" in m:
                line += f"; sampled actions: success {m['sampled_success']:.3f}, return {m['sampled_return']:.2f}"
            if "train_s" in m:
                line += f", training {m['train_s']:.0f} s"
            print(line)
            if a.keep_best:
                b = res[f"{side}_best_median"]
                line = f"  {name}, best evaluation: success {b['success']:.3f}, return {b['return']:.2f}"
                if "sampled_success" in b:
                    line += f"; sampled actions: success {b['sampled_success']:.3f}, return {b['sampled_return']:.2f}"
                kept = ", ".join(f"seed {r['seed']}: iteration {r['best']['iteration']}" for r in res[side])
                print(f"{line} (kept {kept})")


if __name__ == "__main__":
    main()
