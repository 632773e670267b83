#!/usr/bin/env python3
"""How much libtorch's CPU kernels move a PPO run: the determinism section of docs/algorithms/ppo.md.

Runs `hrigym train ppo --config CONFIG --stop-after N` (default: the demo's config, 2 iterations)
twice as it is, then once under each forced kernel choice (ATEN_CPU_CAPABILITY=default: no
AVX2/AVX-512 ATen kernels; MKL_CBWR=AVX2 and MKL_CBWR=COMPATIBLE: MKL's conditional numerical
reproducibility modes), each into its own run folder, and prints, per run and iteration, the
largest relative difference of any metric in metrics.jsonl from the first plain run. The second
plain run must give 0 (the same seed and thread count are bit-identical); the forced kernels
show how far another CPU's rounding moves the same seed. Needs a release build
(`cargo build --release`). Standard library only.

    python3 scripts/kernel_drift.py [--config assets/configs/ppo_demo.toml] [--iterations 2]
"""
import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
BINARY = ROOT / "target" / "release" / "hrigym"
VARIANTS = [
    ("plain (again)", {}),
    ("ATEN_CPU_CAPABILITY=default", {"ATEN_CPU_CAPABILITY": "default"}),
    ("MKL_CBWR=AVX2", {"MKL_CBWR": "AVX2"}),
    ("MKL_CBWR=COMPATIBLE", {"MKL_CBWR": "COMPATIBLE"}),
]


def train(config, iterations, out, extra_env):
    env = {k: v for k, v in os.environ.items() if k not in ("ATEN_CPU_CAPABILITY", "MKL_CBWR")}
    env.update(extra_env)
    cmd = [str(BINARY), "train", "ppo", "--config", str(config), "--stop-after", str(iterations), "--out", str(out)]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({done.returncode}):\n{done.stderr[-2000:]}")
    rows = []
    for n, line in enumerate((out / "metrics.jsonl").read_text().splitlines(), 1):
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError as e:
            sys.exit(f"{out / 'metrics.jsonl'}, line {n}: not JSON ({e.msg})")
    return rows


def largest_relative(a, b):
    """Largest |a - b| / max(|a|, |b|) over the numeric metrics both rows have, and its key."""
    worst, key = 0.0, None
    for k in sorted(a.keys() & b.keys()):
        x, y = a[k], b[k]
        if not isinstance(x, (int, float)) or not isinstance(y, (int, float)):
            continue
        scale = max(abs(x), abs(y))
        rel = abs(x - y) / scale if scale > 0 else 0.0
        if rel > worst:
            worst, key = rel, k
    return worst, key


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", type=pathlib.Path, default=ROOT / "assets" / "configs" / "ppo_demo.toml")
    p.add_argument("--iterations", type=int, default=2)
    a = p.parse_args()
    if not BINARY.exists():
        sys.exit(f"{BINARY}: not built (run `cargo build --release`)")
    if not a.config.is_file():
        sys.exit(f"--config {a.config}: no such file")
    with tempfile.TemporaryDirectory() as tmp:
        base = train(a.config, a.iterations, pathlib.Path(tmp) / "plain", {})
        print(f"{a.config.name}, {a.iterations} iterations; largest relative difference of any metric from a plain run:")
        for i, (name, extra) in enumerate(VARIANTS):
            rows = train(a.config, a.iterations, pathlib.Path(tmp) / f"v{i}", extra)
            if len(rows) != len(base):
                sys.exit(f"{name}: {len(rows)} iterations, the plain run has {len(base)}")
            diffs = [largest_relative(r, b) for r, b in zip(rows, base)]
            cells = ", ".join(f"iteration {r.get('iteration')}: {d:.1e}" + (f" ({k})" if k else "") for r, (d, k) in zip(rows, diffs))
            print(f"  {name:28s} {cells}")


if __name__ == "__main__":
    main()
