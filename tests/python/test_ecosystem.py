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
