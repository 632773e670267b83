"""Run folders from Python's side: TensorBoard's own reader loads a run's event file and finds every
logged tag; the overlay option of ``render`` draws markers; the registry drives registration."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import gymnasium
import numpy as np
import pytest

import hrigym

ROOT = Path(__file__).resolve().parents[2]
BIN = ROOT / "target" / "debug" / "hrigym"


def hrigym_cli(*args: str) -> str:
    assert BIN.is_file(), f"{BIN} missing: scripts/test.sh builds it with cargo test first"
    out = subprocess.run([str(BIN), *args], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_tensorboard_reads_every_logged_tag(tmp_path):
    from tensorboard.backend.event_processing import event_accumulator

    data, run = tmp_path / "grasp", tmp_path / "run"
    hrigym_cli("data", "generate", "--kind", "grasp", "--participants", "4", "--per-goal", "2", "--out", str(data))
    cfg = tmp_path / "cfg.toml"
    cfg.write_text("[run]\neval_every = 10\n[learner.model]\nepochs = 30\n")
    hrigym_cli("train", "phase-ann", "--config", str(cfg), "--dataset", str(data), "--out", str(run))
    logged: set[str] = set()
    steps = {}
    for line in (run / "metrics.jsonl").read_text().splitlines():
        row = json.loads(line)
        for k in row:
            if k != "iteration":
                logged.add(k)
                steps.setdefault(k, []).append(row["iteration"])
    assert {"train/loss", "train/accuracy", "val/loss", "val/accuracy"} <= logged
    acc = event_accumulator.EventAccumulator(str(run / "tb"))
    acc.Reload()
    tags = set(acc.Tags()["scalars"])
    assert logged | {"perf/iterations_per_s"} == tags
    for tag in logged:
        events = acc.Scalars(tag)
        assert [e.step for e in events] == steps[tag], tag
    loss = [e.value for e in acc.Scalars("train/loss")]
    assert loss[-1] < loss[0]


def test_registration_comes_from_the_rust_registry():
    for name, spec in hrigym.TASK_SPECS.items():
        env_spec = gymnasium.spec(spec["gym_id"])
        assert env_spec.kwargs["task"] == name
        assert env_spec.max_episode_steps == spec["max_episode_steps"] == 400
    env = gymnasium.make("hrigym/HandoverH2R-v0")
    assert env.unwrapped._env.dt == pytest.approx(hrigym.TASK_SPECS["handover-h2r"]["frame_skip"] * 0.002)
    layout = env.unwrapped.observation_layout
    assert sum(n for _, n, _ in layout) == env.observation_space.shape[0]
    assert ("cube_pos", 3, False) in layout and not any(p for _, _, p in layout)


def test_render_overlay_draws_markers_and_refuses_bad_ones():
    env = gymnasium.make("hrigym/HandoverH2R-v0", render_mode="rgb_array", width=160, height=120, camera="side", overlay=True)
    env.reset(seed=1)
    with_truth = env.render()
    plain_env = gymnasium.make("hrigym/HandoverH2R-v0", render_mode="rgb_array", width=160, height=120, camera="side")
    plain_env.reset(seed=1)
    plain = plain_env.render()
    assert with_truth.shape == plain.shape == (120, 160, 3)
    assert np.any(with_truth != plain), "the true goal is drawn"
    env.unwrapped.set_overlay(goals=[(0.1, 0.0, 1.2, 0.9)], path=[(0.3, 0.0, 1.0), (0.2, 0.0, 1.1)], text="goal 0 p 0.90")
    predicted = env.render()
    assert np.any(predicted != with_truth)
    env.unwrapped.set_overlay(goals=[(0.1, 0.0)])
    with pytest.raises(ValueError, match="x, y, z, probability"):
        env.render()
    with pytest.raises(ValueError, match="overlay=True"):
        plain_env.unwrapped.set_overlay(text="x")
