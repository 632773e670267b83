#!/usr/bin/env python3
"""Summary of an on-policy run's curve (PPO or TRPO): what the RL tables of docs/ and reports/ quote.

Reads RUN/metrics.jsonl (one JSON object per iteration, written by `hrigym train ppo|trpo`) and
prints: how many rollouts (iterations) had a success among their last 100 training episodes and
the largest such rate; then, around each of the given env-step marks, the median over the
iterations within +-50 000 steps of the rollout success rate (with its range), drop, contact and
timeout shares, the median closest approach and the policy std at the window's end; then the
periodic evaluations' largest success rate and the last five, and which of them the run kept as
its best (RUN/best/selection.json, when there is one). Standard library only.

    python3 scripts/rl_curve.py RUN [--marks 0.2 0.5 1 1.5 2] [--window 50000]
"""
import argparse
import json
import pathlib
import statistics
import sys


MARKS = [0.2, 0.5, 1.0, 1.5, 2.0]  # million env steps
WINDOW = 50_000  # env steps either side of a mark


def near(rows, steps_of, mark, window=WINDOW):
    """The rows whose env-step count (`steps_of(row)`) is within `window` of `mark` million."""
    return [r for r in rows if abs(steps_of(r) - mark * 1e6) <= window]


def load(run):
    path = pathlib.Path(run) / "metrics.jsonl"
    rows = []
    try:
        text = path.read_text()
    except OSError as e:
        sys.exit(f"{path}: {e.strerror}")
    for n, line in enumerate(text.splitlines(), 1):
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError as e:
            sys.exit(f"{path}, line {n}: not JSON ({e.msg})")
    return path, rows


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run")
    p.add_argument("--marks", type=float, nargs="+", default=MARKS, help="million env steps")
    p.add_argument("--window", type=float, default=WINDOW, help="env steps either side of a mark")
    a = p.parse_args()
    path, rows = load(a.run)
    roll = [r for r in rows if "rollout/success_rate" in r and "time/env_steps" in r]
    if not roll:
        sys.exit(f"{path}: no rollout/success_rate rows (not a ppo or trpo run?)")
    wins = [r for r in roll if r["rollout/success_rate"] > 0]
    print(f"{path}: {len(roll)} rollouts, {len(wins)} with a success "
          f"(at most {max(r['rollout/success_rate'] for r in roll):.0%}), last at {roll[-1]['time/env_steps']:.0f} env steps")
    med = lambda w, k: statistics.median(r[k] for r in w)
    for m in a.marks:
        w = near(roll, lambda r: r["time/env_steps"], m, a.window)
        if not w:
            print(f"  {m:.2f} M: no rollouts")
            continue
        s = [r["rollout/success_rate"] for r in w]
        close = [r["rollout/closest_handover_cm"] for r in w if "rollout/closest_handover_cm" in r]
        close_s = f", closest {statistics.median(close):.1f} cm" if close else ""
        print(f"  {m:.2f} M ({len(w)} rollouts): success {statistics.median(s):.0%} ({min(s):.0%}-{max(s):.0%}), "
              f"drop {med(w, 'rollout/drop'):.0%}, contact {med(w, 'rollout/contact'):.0%}, "
              f"timeout {med(w, 'rollout/timeout'):.0%}{close_s}, std {w[-1]['train/std']:.2f}")
    ev = [r for r in rows if "eval/success_rate" in r]
    if ev:
        last = ", ".join(f"{r['eval/success_rate']:.0%}" for r in ev[-5:])
        print(f"  evaluations: {len(ev)}, best {max(r['eval/success_rate'] for r in ev):.0%}, last five {last}")
    record = pathlib.Path(a.run) / "best" / "selection.json"
    if record.is_file():
        try:
            best = json.loads(record.read_text())
            it = best["iteration"]
            values = ", ".join(f"{k} {v:.4g}" for k, v in zip(best["select_by"], best["values"]))
        except (json.JSONDecodeError, KeyError, TypeError) as e:
            sys.exit(f"{record}: not a selection record ({e})")
        steps = next((r["time/env_steps"] for r in rows if r.get("iteration") == it), None)
        at = f" ({steps / 1e6:.2f} M steps)" if steps is not None else ""
        print(f"  kept as best/: iteration {it}{at}, {values}")


if __name__ == "__main__":
    main()
