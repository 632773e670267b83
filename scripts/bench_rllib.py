"""RLlib PPO's sampling rate with hrigym's native vector env against Gymnasium's SyncVectorEnv.

Runs ``examples/rllib_ppo.py`` (same seed, config and budget) alternately with ``--vectorize
native`` and ``--vectorize sync``, ``--repeats`` times each, in fresh Ray sessions, and prints each
run and the medians of RLlib's sampling rate (env steps / env-runner sampling time, which includes
RLlib's connectors and the policy's forward pass). Needs the ``.[rllib]`` extra (its own venv; see
docs/python.md):

    .venv-rllib/bin/python scripts/bench_rllib.py --envs-per-runner 8 --repeats 3
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import pathlib
import statistics

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="handover-r2h")
    ap.add_argument("--envs-per-runner", type=int, default=8)
    ap.add_argument("--iterations", type=int, default=3)
    ap.add_argument("--batch", type=int, default=4096)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    spec = importlib.util.spec_from_file_location("rllib_ppo", ROOT / "examples" / "rllib_ppo.py")
    ex = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ex)
    rates: dict[str, list[float]] = {"native": [], "sync": []}
    for r in range(a.repeats):
        for mode in rates:
            out = ex.main(["--task", a.task, "--vectorize", mode, "--envs-per-runner", str(a.envs_per_runner), "--iterations", str(a.iterations), "--batch", str(a.batch)])
            rates[mode].append(out["sampling_env_steps_per_s_median"])
            print(f"run {r + 1} {mode}: {rates[mode][-1]:.0f} env-steps/s, return {out['episode_return_mean']:.4f}", flush=True)
    med = {m: statistics.median(v) for m, v in rates.items()}
    print(json.dumps({"envs_per_runner": a.envs_per_runner, "runs": rates, "median": med, "native_over_sync": med["native"] / med["sync"]}))


if __name__ == "__main__":
    main()
