#!/usr/bin/env python3
"""The table of scripts/physics_outcomes.sh: each outcome under the first preset with its 95 %
interval (Wilson for rates, a seeded percentile bootstrap for means), and each other preset's
value, marked `out` where it falls outside that interval.

    python3 scripts/physics_outcomes.py OUT_DIR PRESET [PRESET ...]
"""
import json
import math
import random
import sys

TASKS = ["handover-h2r", "handover-r2h", "telemanip"]


def wilson(k, n, z=1.96):
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return p, c - h, c + h


def bootstrap_mean(xs, resamples=2000, seed=0):
    if not xs:
        return float("nan"), float("nan"), float("nan")
    rng = random.Random(seed)
    n = len(xs)
    means = sorted(sum(rng.choice(xs) for _ in range(n)) / n for _ in range(resamples))
    return sum(xs) / n, means[int(0.025 * resamples)], means[int(0.975 * resamples) - 1]


def load(path):
    by = {}
    with open(path) as f:
        for line in f:
            r = json.loads(line)
            by.setdefault(r["controller"], []).append(r["metrics"])
    return by


def outcomes(task, ms):
    """(name, kind, value list or (k, n)) of one controller's episodes."""
    n = len(ms)
    if task == "telemanip":
        mse = [m["telemanip"]["angle_mse"] for m in ms if m.get("telemanip")]
        return [("success", "rate", (sum(m["success"] for m in ms), n)),
                ("angle MSE (rad^2)", "mean", mse)]
    fails = [m.get("failure") for m in ms]
    times = [m["execution_time"] for m in ms if m["success"] and m["execution_time"] is not None]
    return [("success", "rate", (sum(m["success"] for m in ms), n)),
            ("contact", "rate", (fails.count("human_contact"), n)),
            ("drop", "rate", (fails.count("drop"), n)),
            ("timeout", "rate", (fails.count("timeout"), n)),
            ("time (s)", "mean", times)]


def estimate(kind, v):
    return wilson(*v) if kind == "rate" else bootstrap_mean(v)


def fmt(kind, x):
    if kind == "rate":
        return f"{100 * x:.1f} %"
    return f"{x:.3g}" if abs(x) < 0.01 else f"{x:.3f}"


def main():
    out, presets = sys.argv[1], sys.argv[2:]
    if len(presets) < 1:
        sys.exit("usage: physics_outcomes.py OUT_DIR PRESET [PRESET ...]")
    ref = presets[0]
    head = f"| task | controller | outcome | {ref} [95 %] | " + " | ".join(presets[1:]) + " |"
    print(head)
    print("|" + "---|" * (4 + len(presets) - 1))
    inside = {p: [0, 0] for p in presets[1:]}
    for task in TASKS:
        runs = {p: load(f"{out}/{p}/{task}/episodes.jsonl") for p in presets}
        for ctrl in runs[ref]:
            base = outcomes(task, runs[ref][ctrl])
            others = {p: outcomes(task, runs[p][ctrl]) for p in presets[1:]}
            for i, (name, kind, v) in enumerate(base):
                x, lo, hi = estimate(kind, v)
                cells = []
                for p in presets[1:]:
                    y = estimate(kind, others[p][i][2])[0]
                    ok = lo - 1e-12 <= y <= hi + 1e-12 or (math.isnan(x) and math.isnan(y))
                    inside[p][0] += ok
                    inside[p][1] += 1
                    cells.append(fmt(kind, y) + ("" if ok else " (out)"))
                print(f"| {task} | {ctrl} | {name} | {fmt(kind, x)} [{fmt(kind, lo)}, {fmt(kind, hi)}] | "
                      + " | ".join(cells) + " |")
    print()
    for p, (k, n) in inside.items():
        print(f"{p}: {k} of {n} outcomes inside {ref}'s 95 % interval")


if __name__ == "__main__":
    main()
