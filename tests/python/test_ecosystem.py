"""Policies from Python, the .pyi stubs, Minari datasets and behaviour cloning from them."""

from __future__ import annotations

import ast
import importlib.util
import pathlib
import subprocess
import sys

import gymnasium
import numpy as np
import pytest

import hrigym
from hrigym import _native
from hrigym.policies import make, names

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_stubs_match_the_extension_module():
    tree = ast.parse((pathlib.Path(_native.__file__).parent / "_native.pyi").read_text())
    top = set()
    classes: dict[str, set[str]] = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            top.add(node.target.id)
        elif isinstance(node, ast.ClassDef):
            top.add(node.name)
            classes[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("__")}
    public = {n for n in dir(_native) if not n.startswith("_")}
    assert top == public, f"stubs {sorted(top)} vs module {sorted(public)}"
    for cls, methods in classes.items():
        real = {n for n in dir(getattr(_native, cls)) if not n.startswith("_")}
        assert methods == real, f"{cls}: stubs {sorted(methods)} vs module {sorted(real)}"


def test_the_oracle_from_python_hands_over_and_batches_on_the_vector_env():
    assert names("handover-r2h", privileged=True) == list(hrigym.TASK_SPECS["handover-r2h"]["controllers"])
    env = gymnasium.make("hrigym/HandoverR2H-v0")
    policy = make("oracle", env)
    assert policy.privileged
    obs, _ = env.reset(seed=3)
    done, info = False, {}
    while not done:
        action, state = policy.predict(obs)
        assert state is None and action.shape == env.action_space.shape
        obs, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated
    assert info["success"], info
    with pytest.raises(ValueError, match="observation"):
        policy.predict(np.zeros((2, obs.shape[0])))
    with pytest.raises(ValueError, match="unknown policy 'nope'"):
        make("nope", env)
    with pytest.raises(TypeError, match="hrigym env"):
        make("oracle", gymnasium.make("CartPole-v1"))
    env.close()
    vec = hrigym.HrigymVectorEnv(task="handover-r2h", num_envs=2)
    obs, _ = vec.reset(seed=5)
    acts, _ = make("reactive", vec).predict(obs)
    assert acts.shape == (2, vec.single_action_space.shape[0]) and np.all(np.abs(acts) <= 1.0)
    vec.close()


def test_a_two_trial_ray_tune_sweep_over_cli_runs_reports_their_metrics(tmp_path):
    import ray  # noqa: F401  (the .[ray] extra, which the test command installs)
    binary = ROOT / "target" / "debug" / "hrigym"
    data = tmp_path / "grasp"
    gen = subprocess.run([str(binary), "data", "generate", "--kind", "grasp", "--participants", "4", "--per-goal", "1", "--out", str(data)], capture_output=True, text=True)
    assert gen.returncode == 0, gen.stderr
    spec = importlib.util.spec_from_file_location("ray_tune_sweep", ROOT / "examples" / "ray_tune_sweep.py")
    sweep = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(sweep)
    out = sweep.main([
        "--algo", "medirl", "--dataset", str(data), "--hrigym", str(binary), "--storage", str(tmp_path / "tune"),
        "--param", "learner.medirl.adam.lr=0.01,0.05", "--set", "learner.iterations=2", "--set", "learner.validation_participants=0",
        "--metric", "train/nll", "--mode", "min",
    ])
    assert out["trials"] == 2 and out["errors"] == 0, out
    values = [t["train/nll"] for t in out["all"]]
    assert all(np.isfinite(values)) and out["best_value"] == min(values)
    assert out["best_config"]["learner.iterations"] == 2


def test_a_minari_dataset_of_oracle_handovers_reads_back_and_a_clone_learns_from_it(tmp_path, monkeypatch):
    import minari  # the .[minari] extra, which the test command installs

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path))
    out = subprocess.run(
        [sys.executable, "-m", "hrigym.minari", "--task", "handover-r2h", "--episodes", "4", "--dataset-id", "hrigym/handover-r2h/test-v0", "--data-path", str(tmp_path)],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    assert "4 episodes" in out.stdout
    ds = minari.load_dataset("hrigym/handover-r2h/test-v0")
    assert ds.total_episodes == 4 and ds.total_steps > 40
    ep = next(ds.iterate_episodes())
    assert len(ep.observations) == len(ep.actions) + 1
    assert set(ep.infos) == {"success", "time"}
    env = ds.recover_environment()
    obs, _ = env.reset(seed=0)
    assert obs.shape == ds.observation_space.shape
    env.close()
    # Behaviour cloning from it: the loss falls.
    spec = importlib.util.spec_from_file_location("bc_from_minari", ROOT / "examples" / "bc_from_minari.py")
    bc = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bc)
    x, y = bc.dataset_arrays(ds)
    _, losses = bc.train(x, y, epochs=8, seed=0)
    assert losses[-1] < 0.5 * losses[0], losses
    # Bad input is a clear error.
    bad = subprocess.run([sys.executable, "-m", "hrigym.minari", "--task", "nope", "--episodes", "1", "--data-path", str(tmp_path)], capture_output=True, text=True)
    assert bad.returncode == 2 and "unknown task" in bad.stderr


def test_a_dagger_runs_aggregated_dataset_exports_to_minari_with_the_teachers_labels(tmp_path, monkeypatch):
    import minari  # the .[minari] extra, which the test command installs
    from safetensors.numpy import load_file

    binary = ROOT / "target" / "debug" / "hrigym"
    run = tmp_path / "dagger"
    (tmp_path / "d.toml").write_text("[run]\neval_every = 0\n[learner]\nn_envs = 2\niterations = 2\nepisodes = 2\nepochs = 1\nhidden = [16]\n")
    trained = subprocess.run([str(binary), "train", "dagger", "--task", "handover-r2h", "--config", str(tmp_path / "d.toml"), "--out", str(run)], capture_output=True, text=True)
    assert trained.returncode == 0, trained.stderr
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path))

    def export(folder, dataset_id):
        return subprocess.run(
            [sys.executable, "-m", "hrigym.minari", "--from-run", str(folder), "--dataset-id", dataset_id, "--data-path", str(tmp_path)],
            capture_output=True,
            text=True,
        )

    out = export(run, "hrigym/dagger-test/dataset-v0")
    assert out.returncode == 0, out.stderr
    ds = minari.load_dataset("hrigym/dagger-test/dataset-v0")
    t = load_file(str(run / "checkpoint.safetensors"))
    eps = list(ds.iterate_episodes())
    assert ds.total_episodes == 4 and ds.total_steps == len(t["data.obs"])
    # Every recorded state, each once: its observation, the teacher's label, the executed action
    # (the envs' rows interleave in the dataset: put them in episode order by their meta rows).
    meta = t["data.meta"]
    keys = [tuple(k) for k in meta[:, :2].tolist()]
    rank = {k: j for j, k in enumerate(dict.fromkeys(keys))}
    order = sorted(range(len(meta)), key=lambda i: (rank[keys[i]], meta[i, 2]))
    obs = np.concatenate([ep.observations[:-1] for ep in eps]).astype(np.float32)
    labels = np.concatenate([ep.infos["teacher_action"][:-1] for ep in eps]).astype(np.float32)
    actions = np.concatenate([ep.actions for ep in eps]).astype(np.float32)
    assert np.array_equal(obs, t["data.obs"][order])
    assert np.array_equal(labels, t["data.labels"][order])
    assert np.array_equal(actions, t["data.executed"][order])
    assert all(np.isnan(ep.infos["teacher_action"][-1]).all() for ep in eps)
    # Iteration 2's episodes are the student's (beta = 0 after iteration 1 by default).
    by_student = np.concatenate([ep.infos["by_student"][:-1] for ep in eps])
    assert by_student.any() and not by_student.all()
    # An env that cannot be rebuilt as the run's is refused, naming the episode and step.
    other = tmp_path / "other"
    other.mkdir()
    (other / "checkpoint.safetensors").write_bytes((run / "checkpoint.safetensors").read_bytes())
    (other / "config.toml").write_text((run / "config.toml").read_text().replace("[learner.task_overrides]", "[learner.task_overrides]\ngoal_jitter = 0.2"))
    bad = export(other, "hrigym/dagger-test/other-v0")
    assert bad.returncode == 2 and "differs from the recorded one" in bad.stderr, bad.stderr
    missing = export(tmp_path / "nope", "hrigym/dagger-test/nope-v0")
    assert missing.returncode == 2 and "config.toml is missing" in missing.stderr, missing.stderr
