#!/usr/bin/env bash
# The phase detector's feature span and homing labels on reaches of the 3-D pose detector: one
# `train phase-ann` run per setting on a study-level grasp dataset of seed SEED (default 111, no
# evaluation seed), each scored by `eval-predictors --checkpoint` on the dataset's evaluation
# participants; prints accuracy and availability at 50 / 70 / 90 % observed
# (reports/2026-12-24-phase-ann-detector.md).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
SEED=${1:-111}
BIN=./target/release/hrigym
cargo build --release --quiet
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
$BIN data generate --kind grasp --level study --seed "$SEED" --out "$WORK/data" > /dev/null
for setting in 'span = 1' 'span = 3' 'span = 5' 'span = 3;homing_by = "displacement"' \
  'span = 5;homing_by = "displacement"' 'span = 8;homing_by = "displacement"'; do
  printf '[learner.model]\n%s\n' "${setting//;/$'\n'}" > "$WORK/cfg.toml"
  rm -rf "$WORK/run" "$WORK/eval"
  $BIN train phase-ann --dataset "$WORK/data" --config "$WORK/cfg.toml" --out "$WORK/run" > /dev/null
  $BIN eval-predictors --task reach --dataset "$WORK/data" --checkpoint "$WORK/run" --out "$WORK/eval" --json |
    python3 -c '
import json, sys
for r in json.load(sys.stdin):
    if r["method"] == "phase-ann":
        cells = ["%.2f (%.2f)" % (a["accuracy"], a["availability"]) for a in r["at"]]
        print("| " + sys.argv[1] + " | " + " | ".join(cells) + " |")' "${setting//;/, }"
done
