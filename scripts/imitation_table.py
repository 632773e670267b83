"""Prints the tables of scripts/imitation_handover.sh, scripts/finetune_handover.sh and
scripts/imitation_telemanip.sh from the
eval-controllers JSON they wrote: each method's metrics, the students' as median [range] over
their training seeds.

    python3 scripts/imitation_table.py handover OUT TASK...
    python3 scripts/imitation_table.py telemanip OUT
"""

from __future__ import annotations

import json
import os
import re
import statistics
import sys


def cell(rows: list[dict], get, scale: float = 1.0, fmt: str = "{:.0f}") -> str:
    """One value, or the median [min-max] of several; empty where none is defined."""
    v = [get(r) for r in rows]
    v = [x * scale for x in v if x is not None]
    if not v:
        return ""
    if len(v) == 1:
        return fmt.format(v[0])
    return f"{fmt.format(statistics.median(v))} [{fmt.format(min(v))}-{fmt.format(max(v))}]"


def grouped(path: str, name_of) -> dict[str, list[dict]]:
    groups: dict[str, list[dict]] = {}
    for r in json.load(open(path)):
        groups.setdefault(name_of(r["controller"]), []).append(r)
    return groups


def handover(out: str, tasks: list[str]) -> None:
    def name_of(name: str) -> str:
        m = re.search(r"/(bc|dagger|ppo-ft)-[^/]*-(\d+)/best$", name)
        if m:
            return "ppo fine-tuned from dagger" if m.group(1) == "ppo-ft" else m.group(1)
        return name

    for task in tasks:
        # The study level's evaluation (imitation_handover.sh --study) where it was run.
        sets = [(1000, ""), (7000, "")]
        if os.path.exists(f"{out}/eval-{task}-study-1000.json"):
            sets.append((1000, "study-"))
        for first, level in sets:
            groups = grouped(f"{out}/eval-{task}-{level}{first}.json", name_of)
            seeds = {k: len(v) for k, v in groups.items() if k in ("bc", "dagger", "ppo fine-tuned from dagger")}
            at = ", human at the study level" if level else ""
            print(f"\n{task}{at}, seeds {first}-{first + 99} (100 episodes; learners: median [range] over training seeds: {seeds})")
            print("| method | success | time (s) | contact | drop | palm jerk (m^2/s^6) |")
            print("|---|---|---|---|---|---|")
            for name, rs in groups.items():
                print(
                    f"| {name} | {cell(rs, lambda r: r['success_rate'], 100)} % | "
                    f"{cell(rs, lambda r: r['mean_execution_time'], 1, '{:.2f}')} | {cell(rs, lambda r: r['contact'], 100)} % | "
                    f"{cell(rs, lambda r: r['drop'], 100)} % | {cell(rs, lambda r: r['jerk'])} |"
                )


def telemanip(out: str) -> None:
    def name_of(name: str) -> str:
        if re.search(r"/dagger-oracle-telemanip-\d+/best$", name):
            return "dagger (teacher oracle)"
        if re.search(r"/dagger-telemanip-\d+/best$", name):
            return "dagger (teacher oracle-lead)"
        return "predictive-attention" if name.endswith("intent-attention") else name

    for first in (1000, 7000):
        groups = grouped(f"{out}/eval-telemanip-{first}.json", name_of)
        print(f"\ntelemanip at 70 ms, seeds {first}-{first + 99} (100 episodes; students: median [range] over training seeds)")
        print("| method | runs | success | angle MSE (rad^2) | lag (ms) | jerk (m^2/s^6) |")
        print("|---|---|---|---|---|---|")
        for name, rs in groups.items():
            print(
                f"| {name} | {len(rs)} | {cell(rs, lambda r: r['success_rate'], 100)} % | "
                f"{cell(rs, lambda r: r['telemanip']['angle_mse'], 1, '{:.5f}')} | "
                f"{cell(rs, lambda r: r['telemanip']['lag'], 1000)} | {cell(rs, lambda r: r['jerk'], 1, '{:.1f}')} |"
            )


if __name__ == "__main__":
    if len(sys.argv) >= 3 and sys.argv[1] == "handover":
        handover(sys.argv[2], sys.argv[3:])
    elif len(sys.argv) == 3 and sys.argv[1] == "telemanip":
        telemanip(sys.argv[2])
    else:
        sys.exit(__doc__)
