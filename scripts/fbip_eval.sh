#!/usr/bin/env bash
# FBIP and its variants beside every other predictor (a benchmark, ~15 minutes on 2 cores):
# `hrigym benchmark`'s reach and walk suites (seeds 4301 / 4302, split by participant) at both
# levels, then one table of each method's accuracy at 50 / 70 / 90 % observed with its 95 %
# cluster-bootstrap interval over the evaluation participants.
# Usage: scripts/fbip_eval.sh OUT
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
OUT="${1:?usage: fbip_eval.sh OUT}"
BIN="${HRIGYM:-target/release/hrigym}"
mkdir -p "$OUT"
for level in easy study; do
  for suite in reach walk; do
    "$BIN" benchmark --suite "$suite" --level "$level" --out "$OUT/$suite-$level" >/dev/null
  done
done
python3 - "$OUT" <<'PY'
import json, sys, pathlib
out = pathlib.Path(sys.argv[1])
print("| suite | level | method | 50 % | 70 % | 90 % |")
print("|---|---|---|---|---|---|")
for suite in ["reach", "walk"]:
    for level in ["easy", "study"]:
        for table in json.loads((out / f"{suite}-{level}" / "leaderboard.json").read_text()):
            for row in table["rows"]:
                cells = [f"{m['value']:.2f} [{m['lo']:.2f}, {m['hi']:.2f}]" for m in row["metrics"]]
                name = row["method"] + (" (privileged)" if row.get("privileged") else "")
                print(f"| {suite} | {level} | {name} | " + " | ".join(cells) + " |")
PY
