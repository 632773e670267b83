#!/usr/bin/env bash
# Behaviour snapshot for refactors: runs what a refactor must not change and writes it to OUT, so
# two snapshots (before and after) compare with `diff -r`. Every file is deterministic for a given
# commit and machine (latency and wall-clock fields are left out):
#   controllers-TASK.json   eval-controllers --json, 30 episodes of the task's default drivers
#   predictors-BENCH.json   eval-predictors --json on a small reach / walking dataset, latency removed
#   train-ALGO.jsonl        the first 3 lines of metrics.jsonl of a short run of every algorithm
#   policies-TASK.json      eval-controllers --json, 10 episodes of the observation-only policies
#                           (bip, ebip, kalman-ca; ppo mean and sampled; predictive-attention)
#                           loaded from those runs
# Usage: scripts/behaviour_snapshot.sh OUT [BIN]   (BIN defaults to target/release/hrigym, built here)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
OUT="${1:?usage: behaviour_snapshot.sh OUT [BIN]}"
BIN="${2:-}"
if [ -z "$BIN" ]; then
  cargo build --release --quiet
  BIN=./target/release/hrigym
fi
PY=python3
[ -x .venv/bin/python ] && PY=.venv/bin/python
rm -rf "$OUT"
mkdir -p "$OUT"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT

for task in handover-h2r handover-r2h telemanip; do
  $BIN eval-controllers --task "$task" --episodes 30 --seed 0 --json >"$OUT/controllers-$task.json"
done

$BIN data generate --kind grasp --participants 4 --per-goal 2 --seed 7 --out "$WORK/grasp" >/dev/null
$BIN data generate --kind walk --participants 6 --seed 7 --out "$WORK/walk" >/dev/null
$BIN data preprocess "$WORK/grasp" --out "$WORK/mdp" >/dev/null
$BIN data generate --kind telemanip --operators 4 --episodes 3 --seed 7 --out "$WORK/tele" >/dev/null

no_latency() {
  "$PY" -c 'import json,sys
r=json.load(sys.stdin)
for m in r:
    m.pop("latency_us",None)
print(json.dumps(r,sort_keys=False))'
}
$BIN eval-predictors --task reach --dataset "$WORK/grasp" --out "$WORK/pred-reach" --json | no_latency >"$OUT/predictors-reach.json"
$BIN eval-predictors --task walk --dataset "$WORK/walk" --out "$WORK/pred-walk" --json | no_latency >"$OUT/predictors-walk.json"

train() {
  local name="$1"
  shift
  $BIN train "$@" --stop-after 3 --out "$WORK/run-$name" >/dev/null 2>&1 || {
    echo "train $name failed:" >&2
    $BIN train "$@" --stop-after 3 --out "$WORK/run-$name-retry" >&2 || true
    exit 1
  }
  head -3 "$WORK/run-$name/metrics.jsonl" >"$OUT/train-$name.jsonl"
}
train phase-ann phase-ann --dataset "$WORK/grasp"
train phase-ann-walk phase-ann --dataset "$WORK/walk" --task walk
train bip-r2h bip --task handover-r2h --episodes 6
train bip-h2r bip --task handover-h2r --episodes 6
train intent-attention intent --model attention --data "$WORK/tele" --config assets/configs/intent_demo.toml
train intent-lstm intent --model lstm --data "$WORK/tele" --config assets/configs/intent_demo.toml
train ppo ppo --config assets/configs/ppo_demo.toml
train trpo trpo --task handover-r2h
train infogail infogail --data "$WORK/mdp" --config assets/configs/infogail_demo.toml
train medirl medirl --dataset "$WORK/grasp"
train smeirl smeirl --dataset "$WORK/grasp"
$BIN train bip --task handover-r2h --episodes 12 --out "$WORK/bip-r2h" >/dev/null
$BIN train bip --task handover-h2r --episodes 12 --out "$WORK/bip-h2r" >/dev/null
$BIN eval-controllers --task handover-r2h --controller bip --controller ebip --controller kalman-ca \
  --policy-run "$WORK/bip-r2h" --policy "$WORK/run-ppo" --episodes 10 --seed 1000 --json >"$OUT/policies-handover-r2h.json"
$BIN eval-controllers --task handover-r2h --policy "$WORK/run-ppo" --sample --episodes 10 --seed 1000 --json \
  >"$OUT/policies-handover-r2h-sampled.json"
$BIN eval-controllers --task handover-h2r --controller bip --controller ebip --controller kalman-ca \
  --policy-run "$WORK/bip-h2r" --episodes 10 --seed 1000 --json >"$OUT/policies-handover-h2r.json"
$BIN eval-controllers --task telemanip --policy "$WORK/run-intent-attention" --policy "$WORK/run-intent-lstm" \
  --episodes 10 --seed 1000 --json >"$OUT/policies-telemanip.json"
# Run folders are named by their (temporary) path in the tables.
sed -i "s|$WORK|WORK|g" "$OUT"/policies-*.json
echo "snapshot written to $OUT ($(ls "$OUT" | wc -l) files)"
