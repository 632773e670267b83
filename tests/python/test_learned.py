"""The Rust-learned policies and the predictors from Python: the same numbers as the command line."""

from __future__ import annotations

import csv
import json
import pathlib
import subprocess

import gymnasium
import numpy as np
import pytest

import hrigym
from hrigym import policies, predictors

ROOT = pathlib.Path(__file__).resolve().parents[2]
BINARY = ROOT / "target" / "debug" / "hrigym"
TINY_PPO = "[run]\ncheckpoint_every = 1\neval_every = 0\n[learner]\nn_envs = 2\ntotal_steps = 400\neval_episodes = 1\nhidden = [16]\nn_steps = 200\n[learner.update]\nbatch_size = 100\nn_epochs = 1\n"
TINY_DAGGER = "[run]\ncheckpoint_every = 1\neval_every = 0\n[learner]\nn_envs = 2\niterations = 2\nepisodes = 2\nepochs = 1\nhidden = [16]\nhistory = 3\neval_episodes = 1\n"


def cli(*args: str) -> str:
    out = subprocess.run([str(BINARY), *args], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out.stdout


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, pathlib.Path]:
    tmp = tmp_path_factory.mktemp("runs")
    cli("train", "bip", "--task", "handover-r2h", "--episodes", "6", "--out", str(tmp / "bip"))
    (tmp / "tiny.toml").write_text(TINY_PPO)
    cli("train", "ppo", "--task", "handover-r2h", "--config", str(tmp / "tiny.toml"), "--out", str(tmp / "ppo"))
    (tmp / "dagger.toml").write_text(TINY_DAGGER)
    cli("train", "dagger", "--task", "handover-r2h", "--config", str(tmp / "dagger.toml"), "--out", str(tmp / "dagger"))
    return {"bip": tmp / "bip", "ppo": tmp / "ppo", "dagger": tmp / "dagger"}


def episodes(policy, env, seeds) -> list[dict]:
    out = []
    for s in seeds:
        obs, _ = env.reset(seed=s)
        done, info = False, {}
        while not done:
            action, _ = policy.predict(obs)
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        out.append(info)
    return out


@pytest.fixture(scope="module")
def intent_runs(tmp_path_factory) -> dict[str, pathlib.Path]:
    tmp = tmp_path_factory.mktemp("intent")
    cli("data", "generate", "--kind", "telemanip", "--operators", "3", "--episodes", "2", "--seed", "4", "--out", str(tmp / "tele"))
    (tmp / "tiny.toml").write_text("[learner]\nepochs = 2\nstride = 4\n")
    for model in ("lstm", "attention"):
        cli("train", "intent", "--model", model, "--data", str(tmp / "tele"), "--config", str(tmp / "tiny.toml"), "--out", str(tmp / model))
    return {"predictive-lstm": tmp / "lstm", "predictive-attention": tmp / "attention"}


@pytest.mark.parametrize("name", ["bip", "ebip", "kalman-ca", "ppo", "dagger", "predictive-lstm", "predictive-attention"])
def test_a_learned_policy_from_python_scores_what_eval_controllers_scores(runs, intent_runs, name):
    task, env_id = ("telemanip", "hrigym/Telemanip-v0") if name.startswith("predictive") else ("handover-r2h", "hrigym/HandoverR2H-v0")
    run = intent_runs[name] if name.startswith("predictive") else runs[name if name in ("ppo", "dagger") else "bip"]
    env = gymnasium.make(env_id)
    policy = policies.make(name, env, run=run)
    assert not policy.privileged and name in policies.names(task, privileged=False)
    infos = episodes(policy, env, [1000, 1001])
    flag = ["--policy", str(run)] if name in ("ppo", "dagger") else ["--controller", name, "--policy-run", str(run)]
    (want,) = json.loads(cli("eval-controllers", "--task", task, *flag, "--episodes", "2", "--seed", "1000", "--json"))
    assert np.mean([i["success"] for i in infos]) == want["success_rate"]
    times = [i["execution_time"] for i in infos if i["execution_time"] is not None]
    # No success: the mean time is NaN, which JSON writes as null.
    if want["mean_execution_time"] is None:
        assert not times
    else:
        assert np.mean(times) == pytest.approx(want["mean_execution_time"], rel=1e-12)
    assert np.mean([i["min_human_distance"] for i in infos]) == pytest.approx(want["min_human_distance"], rel=1e-12)
    assert np.mean([i["jerk"] for i in infos]) == pytest.approx(want["jerk"], rel=1e-12)
    env.close()


def test_a_sampled_ppo_policy_from_python_replays_eval_controllers_sample(runs):
    # Both seed the Gaussian's draws with the episode's seed: the same episodes, bit for bit.
    env = gymnasium.make("hrigym/HandoverR2H-v0")
    policy = policies.make("ppo", env, run=runs["ppo"], sample=True)
    assert policy.sample
    infos = episodes(policy, env, [1000, 1001])
    flag = ["--policy", str(runs["ppo"]), "--sample", "--episodes", "2", "--seed", "1000", "--json"]
    (want,) = json.loads(cli("eval-controllers", "--task", "handover-r2h", *flag))
    assert want["controller"].endswith("(sampled)")
    assert np.mean([i["min_human_distance"] for i in infos]) == pytest.approx(want["min_human_distance"], rel=1e-12)
    assert np.mean([i["jerk"] for i in infos]) == pytest.approx(want["jerk"], rel=1e-12)
    (mean,) = json.loads(cli("eval-controllers", "--task", "handover-r2h", *[f for f in flag if f != "--sample"]))
    assert mean["jerk"] != want["jerk"]
    with pytest.raises(ValueError, match="only ppo and trpo have a Gaussian policy to sample, not 'bip'"):
        policies.make("bip", env, run=runs["bip"], sample=True)
    with pytest.raises(ValueError, match="scripted controller: it has no Gaussian"):
        policies.make("oracle", env, sample=True)
    env.close()


def test_a_runs_best_checkpoint_loads_from_python_as_a_run(runs):
    # RUN/best is a run folder of its own: Python's policy scores what eval-controllers scores.
    best = runs["ppo"] / "best"
    record = json.loads((best / "selection.json").read_text())
    assert record["iteration"] == 1 and record["select_by"] == ["eval/success_rate", "eval/return"]
    env = gymnasium.make("hrigym/HandoverR2H-v0")
    infos = episodes(policies.make("ppo", env, run=best), env, [1000])
    (want,) = json.loads(cli("eval-controllers", "--task", "handover-r2h", "--policy", str(best), "--episodes", "1", "--seed", "1000", "--json"))
    assert infos[0]["jerk"] == pytest.approx(want["jerk"], rel=1e-12)
    assert infos[0]["min_human_distance"] == pytest.approx(want["min_human_distance"], rel=1e-12)
    env.close()
    # scripts/rl_curve.py names the evaluation the run kept.
    curve = subprocess.run(["python3", str(ROOT / "scripts" / "rl_curve.py"), str(runs["ppo"])], capture_output=True, text=True)
    assert curve.returncode == 0, curve.stderr
    assert "kept as best/: iteration 1 (0.00 M steps), eval/success_rate" in curve.stdout, curve.stdout


def test_learned_policies_restart_with_every_episode_and_batch_on_the_vector_env(runs):
    # Two episodes back to back (the second continues the env's generator): the single env's
    # reset and the vector env's autoreset both restart the filter, so the actions agree.
    single = hrigym.HrigymEnv(task="handover-r2h")
    vec = hrigym.HrigymVectorEnv(num_envs=1, task="handover-r2h", threads=1)
    p1, p2 = policies.make("bip", single, run=runs["bip"]), policies.make("bip", vec, run=runs["bip"])
    a_single, a_vec = [], []
    obs, _ = single.reset(seed=1000)
    for episode in range(2):
        if episode:
            obs, _ = single.reset()
        done = False
        while not done:
            a, _ = p1.predict(obs)
            a_single.append(a.copy())
            obs, _, term, trunc, _ = single.step(a)
            done = term or trunc
    obs, _ = vec.reset(seed=1000)
    ended = 0
    while ended < 2:
        a, _ = p2.predict(obs)
        assert a.shape == (1, single.action_space.shape[0])
        a_vec.append(a[0].copy())
        obs, _, term, trunc, _ = vec.step(a)
        if term[0] or trunc[0]:
            ended += 1
            if ended < 2:
                # The autoreset step: its action is ignored, the next observation starts episode 2.
                a, _ = p2.predict(obs)
                obs, *_ = vec.step(a)
    assert len(a_vec) == len(a_single)
    np.testing.assert_array_equal(np.array(a_vec), np.array(a_single))
    # A batch of two envs on equal seeds gives equal rows.
    vec2 = hrigym.HrigymVectorEnv(num_envs=2, task="handover-r2h")
    p = policies.make("ebip", vec2, run=runs["bip"])
    obs, _ = vec2.reset(seed=[7, 7])
    for _ in range(30):
        a, _ = p.predict(obs)
        np.testing.assert_array_equal(a[0], a[1])
        obs, *_ = vec2.step(a)
    with pytest.raises(ValueError, match=r"observation: expected shape \(2, "):
        p.predict(obs[0])


def test_learned_policies_refuse_what_they_cannot_use(runs, tmp_path):
    env = gymnasium.make("hrigym/HandoverR2H-v0")
    with pytest.raises(ValueError, match="'fbip' was renamed 'bip'"):
        policies.make("fbip", env)
    with pytest.raises(ValueError, match="'fbip' was renamed 'bip'"):
        predictors.make("fbip", "reach")
    with pytest.raises(ValueError, match="loads its primitives from a run"):
        policies.make("bip", env)
    with pytest.raises(FileNotFoundError, match="no such folder"):
        policies.make("bip", env, run=tmp_path / "nope")
    with pytest.raises(ValueError, match="is a 'bip' run, not a 'ppo' run"):
        policies.make("ppo", env, run=runs["bip"])
    with pytest.raises(ValueError, match="privileged = false"):
        policies.make("bip", gymnasium.make("hrigym/HandoverR2H-v0", privileged=True), run=runs["bip"])
    with pytest.raises(ValueError, match="trained on handover-r2h, not handover-h2r"):
        policies.make("ppo", gymnasium.make("hrigym/HandoverH2R-v0"), run=runs["ppo"])
    # A run trained with the continuous closure needs an env with the same closure.
    with pytest.raises(ValueError, match='trained with closure = "continuous" .*, the env\'s closure is "latched"'):
        policies.make("ppo", gymnasium.make("hrigym/HandoverR2H-v0", closure="latched"), run=runs["ppo"])
    with pytest.raises(ValueError, match="scripted controller: it loads nothing"):
        policies.make("oracle", env, run=runs["bip"])
    with pytest.raises(ValueError, match="observation-only: kalman-ca, still, bip, ebip, ppo, trpo"):
        policies.make("nope", env)
    policy = policies.make("bip", env, run=runs["bip"])
    obs, _ = env.reset(seed=1)
    bad = obs.copy()
    bad[3] = np.nan
    with pytest.raises(ValueError, match=r"observation\[3\] is NaN"):
        policy.predict(bad)
    # A truncated checkpoint is an error naming the file.
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "config.toml").write_text((runs["ppo"] / "config.toml").read_text())
    (broken / "checkpoint.safetensors").write_bytes((runs["ppo"] / "checkpoint.safetensors").read_bytes()[:100])
    with pytest.raises(ValueError, match="checkpoint.safetensors: not a readable checkpoint"):
        policies.make("ppo", env, run=broken)
    env.close()


@pytest.fixture(scope="module")
def reach(tmp_path_factory) -> tuple[pathlib.Path, pathlib.Path]:
    tmp = tmp_path_factory.mktemp("reach")
    cli("data", "generate", "--kind", "grasp", "--participants", "4", "--per-goal", "1", "--seed", "3", "--out", str(tmp / "data"))
    cli("eval-predictors", "--task", "reach", "--dataset", str(tmp / "data"), "--out", str(tmp / "eval"))
    return tmp / "data", tmp / "eval"


def test_the_predictors_from_python_score_what_eval_predictors_scores(reach):
    data, report = reach
    trials = predictors.load_trials(data, "reach")
    goals = trials["goals"]
    assert goals.shape == (3, 3) and trials["train"] and trials["eval"]
    assert {t["participant"] for t in trials["train"]}.isdisjoint({t["participant"] for t in trials["eval"]})
    with open(report / "metrics.csv") as f:
        want = {(r["method"], float(r["fraction"])): r for r in csv.DictReader(f)}
    assert predictors.NAMES == ["linear", "kalman-cv", "kalman-ca", "particle", "particle-destinations", "bip"]
    # Every method of the reach report; particle-destinations walks to a room's destinations only.
    reach_names = [n for n in predictors.NAMES if (n, 0.5) in want]
    assert [n for n in predictors.NAMES if n not in reach_names] == ["particle-destinations"]
    with pytest.raises(ValueError, match="a walking method"):
        predictors.make("particle-destinations", "reach")
    for name in reach_names:
        p = predictors.make(name, "reach", dataset=data if name == "bip" else None)
        at = {0.5: [], 0.7: [], 0.9: []}
        for trial in trials["eval"]:
            p.reset()
            n = len(trial["times"])
            cuts = {int(np.clip(np.ceil(tau * n), 1, n)): tau for tau in at}
            for k in range(n):
                p.observe(trial["times"][k], trial["points"][k])
                if k + 1 in cuts:
                    at[cuts[k + 1]].append((p.predict(goals), trial["goal"]))
        for tau, preds in at.items():
            made = [(pr, g) for pr, g in preds if pr is not None]
            # The Rust harness's argmax keeps the last of equal probabilities.
            best = [len(pr[1]) - 1 - int(np.argmax(pr[1][::-1])) for pr, _ in made]
            correct = sum(b == g for b, (_, g) in zip(best, made))
            row = want[(name, tau)]
            assert correct / len(preds) == pytest.approx(float(row["accuracy"]), rel=1e-12), (name, tau)
            nll = np.mean([-np.log(max(pr[1][g], 1e-12)) for pr, g in made])
            assert nll == pytest.approx(float(row["nll"]), rel=1e-9), (name, tau)
            for pr, _ in made:
                assert pr[1].shape == (3,) and abs(pr[1].sum() - 1.0) < 1e-9 and pr[0].shape == (3,)


def test_a_predictor_forecasts_a_steady_motion_and_refuses_bad_samples():
    p = predictors.make("kalman-cv", "walk")
    assert p.dim == 2 and p.predict(np.zeros((2, 2))) is None and p.forecast(0.5) is None
    t = np.arange(40) / 7.5
    p.observe_many(t, np.stack([0.8 * t, -0.3 * t], axis=1))
    f = p.forecast(1.0)
    assert np.allclose(f, [0.8 * (t[-1] + 1.0), -0.3 * (t[-1] + 1.0)], atol=0.05), f
    with pytest.raises(ValueError, match="z: expected 2 values, got 3"):
        p.observe(10.0, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="bad observation"):
        p.observe(0.0, [0.0, 0.0])
    with pytest.raises(ValueError, match=r"goals: expected shape \(k >= 1, 2\)"):
        p.predict(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="horizon"):
        p.forecast(float("nan"))
    with pytest.raises(ValueError, match="unknown 'nope'; valid: linear, kalman-cv, kalman-ca, particle, particle-destinations, bip"):
        predictors.make("nope")
    with pytest.raises(ValueError, match="benchmark: unknown 'swim'"):
        predictors.make("linear", "swim")
    with pytest.raises(ValueError, match="pass dataset=DIR"):
        predictors.make("bip")
    with pytest.raises(FileNotFoundError, match="no such folder"):
        predictors.load_trials("/nonexistent/dataset")


def test_the_walking_particle_filter_walks_to_the_datasets_own_destinations(tmp_path):
    cfg = tmp_path / "room.toml"
    cfg.write_text('kind = "walk"\n[walk]\ndestinations = [[3.0, -1.5], [4.0, 0.0], [3.0, 1.5]]\n')
    data = tmp_path / "walk"
    cli("data", "generate", "--config", str(cfg), "--participants", "2", "--per-goal", "1", "--seed", "4", "--out", str(data))
    trials = predictors.load_trials(data, "walk")
    assert trials["goals"].shape == (3, 2)
    p = predictors.make("particle-destinations", "walk", dataset=data)
    for trial in trials["eval"]:
        p.reset()
        p.observe_many(trial["times"], trial["points"])
        endpoint, probs = p.predict(trials["goals"])
        # At the end of the walk the filter's weight is on the walker's own destination.
        assert probs.shape == (3,) and int(np.argmax(probs)) == trial["goal"], (trial["goal"], probs)
        assert np.allclose(endpoint, trials["goals"][trial["goal"]])
    with pytest.raises(ValueError, match="'linear' learns nothing from a dataset"):
        predictors.make("linear", "walk", dataset=data)
    with pytest.raises(ValueError, match="'particle' learns nothing from a dataset here"):
        predictors.make("particle", "reach", dataset=data)
    with pytest.raises(ValueError, match="'particle' learns nothing from a dataset here"):
        predictors.make("particle", "walk", dataset=data)
