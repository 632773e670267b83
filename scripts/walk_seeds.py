#!/usr/bin/env python3
"""The walking benchmark over many datasets: the multi-seed walking figures of docs/ and reports/.

For each seed, `hrigym data generate --kind walk --seed S` and `hrigym eval-predictors --task
walk --json` (the particle filter's own seed stays 0), then prints, per method, the median
(and mean) accuracy over the datasets at 50 / 70 / 90 % observed and on how many datasets it is higher
at 90 % than at 50 %; the particle filter against Kalman CV
paired by dataset (ahead / tied / behind, in trials, and the two-sided sign test's p, ties
dropped); and the particle filter's errors at 70 % summed over the datasets (true destination
-> predicted, counts). Needs a release build (`cargo build --release`), or `--hrigym` naming
another build (an earlier commit's, to compare). Standard library only.

    python3 scripts/walk_seeds.py [--seeds 0,3-15] [--hrigym target/release/hrigym] [--json]
"""
import argparse
import json
import math
import pathlib
import statistics
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
FRACTIONS = ["50 %", "70 %", "90 %"]


def seeds_of(text):
    """'0,3-15' -> [0, 3, 4, ..., 15]."""
    out = []
    for part in text.split(","):
        part = part.strip()
        try:
            if "-" in part:
                lo, hi = (int(x) for x in part.split("-", 1))
                if hi < lo:
                    raise ValueError
                out.extend(range(lo, hi + 1))
            else:
                out.append(int(part))
        except ValueError:
            sys.exit(f"--seeds: '{part}' is not a seed or a range LOW-HIGH")
    return out


def run(cmd):
    done = subprocess.run([str(c) for c in cmd], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{' '.join(map(str, cmd))} failed ({done.returncode}):\n{done.stderr[-2000:]}")
    return done.stdout


def sign_test(ahead, behind):
    """Two-sided exact binomial test of ahead vs behind (ties dropped)."""
    n = ahead + behind
    if n == 0:
        return 1.0
    k = min(ahead, behind)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2**n
    return min(1.0, 2 * tail)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0,3-15", help="dataset seeds: a list and ranges, e.g. 0,3-15")
    ap.add_argument("--hrigym", default=str(ROOT / "target" / "release" / "hrigym"), help="the hrigym binary")
    ap.add_argument("--json", action="store_true", help="also print the summary as JSON")
    args = ap.parse_args()
    binary = pathlib.Path(args.hrigym)
    if not binary.is_file():
        sys.exit(f"--hrigym: {binary} not found (build it: cargo build --release)")
    seeds = seeds_of(args.seeds)
    acc, confusion = {}, {}
    with tempfile.TemporaryDirectory(prefix="walk_seeds_") as tmp:
        for s in seeds:
            data, rep = pathlib.Path(tmp) / f"walk{s}", pathlib.Path(tmp) / f"rep{s}"
            run([binary, "data", "generate", "--kind", "walk", "--seed", s, "--out", data])
            report = json.loads(run([binary, "eval-predictors", "--task", "walk", "--dataset", data, "--out", rep, "--json"]))
            for m in report:
                acc.setdefault(m["method"], []).append([a["accuracy"] for a in m["at"]])
                if m["method"] == "particle":
                    trials = m["trials"]
                    for g, row in enumerate(m["at"][1]["confusion"]):
                        for p, c in enumerate(row):
                            if p != g and c:
                                confusion[(g, p)] = confusion.get((g, p), 0) + c
            print(f"seed {s}: " + ", ".join(f"{m} {a[-1][1]:.3f}" for m, a in acc.items()) + " at 70 %", file=sys.stderr)
    print(f"median (mean) accuracy over {len(seeds)} walking datasets (seeds {args.seeds}), at {' / '.join(FRACTIONS)}:")
    summary = {"seeds": seeds, "median": {}, "particle_vs_kalman_cv": {}, "particle_errors_at_70": {}}
    summary["rises"], summary["mean"] = {}, {}
    for m, rows in acc.items():
        med = [statistics.median(r[i] for r in rows) for i in range(3)]
        mean = [statistics.mean(r[i] for r in rows) for i in range(3)]
        rises = sum(r[2] > r[0] for r in rows)
        summary["median"][m], summary["mean"][m], summary["rises"][m] = med, mean, rises
        print(
            f"  {m:10s} " + " / ".join(f"{x:.3f}" for x in med)
            + "   (mean " + " / ".join(f"{x:.3f}" for x in mean)
            + f"; higher at 90 % than at 50 % on {rises} of {len(rows)})"
        )
    if "particle" in acc and "kalman-cv" in acc:
        print("particle filter against Kalman CV, paired by dataset (difference in trials):")
        for i, f in enumerate(FRACTIONS):
            d = [round((p[i] - k[i]) * trials) for p, k in zip(acc["particle"], acc["kalman-cv"])]
            ahead, tied, behind = sum(x > 0 for x in d), sum(x == 0 for x in d), sum(x < 0 for x in d)
            p = sign_test(ahead, behind)
            summary["particle_vs_kalman_cv"][f] = {"differences": d, "ahead": ahead, "tied": tied, "behind": behind, "sign_test_p": p}
            print(f"  {f}: ahead {ahead}, tied {tied}, behind {behind} (sign test p = {p:.3f}); {d}")
        errors = sum(confusion.values())
        print(f"particle filter's errors at 70 % ({errors} in {trials * len(seeds)} trials), true -> predicted destination:")
        for (g, p), c in sorted(confusion.items(), key=lambda kv: -kv[1]):
            summary["particle_errors_at_70"][f"{g}->{p}"] = c
            print(f"  {g} -> {p}: {c}")
    if args.json:
        print(json.dumps(summary))


if __name__ == "__main__":
    main()
