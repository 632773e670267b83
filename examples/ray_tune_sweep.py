"""A Ray Tune sweep over the hyper-parameters of an `hrigym train` learner, each trial a CLI run.

    python examples/ray_tune_sweep.py --algo ppo --param learner.update.learning_rate=1e-4,3e-4,1e-3 \
        --set learner.total_steps=16384 --metric rollout/return --mode max

Each trial writes a TOML config (the `--set` values plus one point of the grid over the `--param`
values, dotted keys into the config's tables), runs `hrigym train ALGO --config cfg.toml --out
RUN [--dataset DIR] --seed SEED` in the trial's folder, follows the run's `metrics.jsonl` while it
runs and reports every line to Tune (`ray.tune.report`), so Tune sees the learning curve, can
stop or schedule trials on it, and the run folder (checkpoint, TensorBoard events) stays beside
the trial. The best config by the last reported `--metric` is printed as JSON. Needs the optional
extra: `pip install ".[ray]"` and a built `hrigym` binary (`--hrigym`, default
target/release/hrigym).
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import pathlib
import subprocess
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]


def parse_value(text: str):
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    if text in ("true", "false"):
        return text == "true"
    return text


def toml_text(values: dict) -> str:
    """A TOML document of dotted keys (`learner.update.learning_rate`) -> values."""
    tables: dict[str, dict] = {}
    for key, v in values.items():
        table, _, leaf = key.rpartition(".")
        tables.setdefault(table, {})[leaf] = v
    out = []
    for table in sorted(tables):
        if table:
            out.append(f"[{table}]")
        for k, v in tables[table].items():
            out.append(f"{k} = {json.dumps(v)}")
    return "\n".join(out) + "\n"


def trial(config: dict) -> None:
    """One Tune trial: a CLI run whose metrics stream to Tune."""
    from ray import tune

    here = pathlib.Path(tune.get_context().get_trial_dir())
    here.mkdir(parents=True, exist_ok=True)
    cfg = here / "config_in.toml"
    cfg.write_text(toml_text(config["values"]))
    run = here / "run"
    cmd = [config["hrigym"], "train", config["algo"], "--config", str(cfg), "--out", str(run), "--seed", str(config["seed"])]
    if config.get("dataset"):
        cmd += ["--dataset", config["dataset"]]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen = 0

    def drain() -> None:
        nonlocal seen
        path = run / "metrics.jsonl"
        if not path.exists():
            return
        lines = path.read_text().splitlines()
        complete = lines if path.read_text().endswith("\n") else lines[:-1]
        for line in complete[seen:]:
            tune.report({k: v for k, v in json.loads(line).items() if isinstance(v, (int, float))})
        seen = len(complete)

    while proc.poll() is None:
        drain()
        time.sleep(0.5)
    drain()
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed: {proc.stderr.read().strip()}")


def main(argv: list[str] | None = None) -> dict:
    import ray
    from ray import tune

    ap = argparse.ArgumentParser(description="Ray Tune sweep over an hrigym learner's hyper-parameters")
    ap.add_argument("--algo", default="ppo")
    ap.add_argument("--param", action="append", default=[], help="KEY=V1,V2,... (grid)")
    ap.add_argument("--set", action="append", default=[], help="KEY=VALUE (every trial)")
    ap.add_argument("--dataset", default=None)
    ap.add_argument("--metric", default="rollout/return")
    ap.add_argument("--mode", default="max", choices=["max", "min"])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--hrigym", default=str(ROOT / "target" / "release" / "hrigym"))
    ap.add_argument("--storage", default=str(ROOT / "out" / "ray_tune"))
    ap.add_argument("--concurrent", type=int, default=1, help="trials at a time (each run uses its own threads)")
    a = ap.parse_args(argv)
    if not os.path.exists(a.hrigym):
        raise SystemExit(f"--hrigym {a.hrigym}: no such binary (cargo build --release)")
    fixed = {k: parse_value(v) for k, v in (s.split("=", 1) for s in a.set)}
    grid_keys, grid_vals = [], []
    for p in a.param:
        k, vals = p.split("=", 1)
        grid_keys.append(k)
        grid_vals.append([parse_value(v) for v in vals.split(",")])
    points = [dict(fixed, **dict(zip(grid_keys, combo))) for combo in itertools.product(*grid_vals)] or [fixed]
    ray.init(num_cpus=max(1, a.concurrent), include_dashboard=False, log_to_driver=False)
    space = {
        "values": tune.grid_search(points),
        "algo": a.algo,
        "dataset": os.path.abspath(a.dataset) if a.dataset else None,
        "seed": a.seed,
        "hrigym": os.path.abspath(a.hrigym),
    }
    tuner = tune.Tuner(
        tune.with_resources(trial, {"cpu": 1}),
        param_space=space,
        tune_config=tune.TuneConfig(metric=a.metric, mode=a.mode, max_concurrent_trials=a.concurrent),
        run_config=tune.RunConfig(storage_path=os.path.abspath(a.storage), name=f"sweep_{a.algo}", verbose=0),
    )
    results = tuner.fit()
    if results.errors and len(results.errors) == len(results):
        ray.shutdown()
        raise SystemExit(f"every trial failed; the first: {results.errors[0]}")
    best = results.get_best_result()
    out = {
        "metric": a.metric,
        "mode": a.mode,
        "trials": len(results),
        "errors": len(results.errors),
        "best_config": best.config["values"],
        "best_value": best.metrics.get(a.metric),
        "all": [{"config": r.config["values"], a.metric: r.metrics.get(a.metric)} for r in results],
    }
    print(json.dumps(out))
    ray.shutdown()
    return out


if __name__ == "__main__":
    main()
