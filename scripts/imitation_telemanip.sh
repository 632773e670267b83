#!/usr/bin/env bash
# DAgger on telemanip against the delay-compensating policies, on two sets of unseen seeds: the
# telemanipulation table of docs/algorithms/dagger.md.
#
#   scripts/imitation_telemanip.sh [--out DIR] [--seeds "1 2 3"]
#
# Trains (a finished run in DIR is reused): an attention intent network on the default intent
# dataset (10 operators x 20 episodes, seed 0: the runs of docs/algorithms/intent.md), a dagger
# student of the lead teacher on each training seed (assets/configs/dagger_telemanip.toml:
# `oracle-lead`, the planned intent 0.15 s ahead) and one of the undelayed `oracle` on the first
# seed. Then 100 episodes at 70 ms mean delay (assets/configs/telemanip_delay70.toml) on seeds
# 1000-1099 and 7000-7099 of naive, oracle, oracle-lead, predictive-attention and each student
# (best/, chosen on the runs' own evaluation seeds 5000-5029). Prints success, angle MSE, lag and
# fingertip jerk: median and range over the training seeds.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=out/imitation-telemanip
SEEDS="1 2 3"
while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUT=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
cargo build --release -q
BIN=target/release/hrigym
mkdir -p "$OUT"
finished() { [ -f "$1/checkpoint.safetensors" ] && grep -q "\"iteration\":$2" "$1/metrics.jsonl" 2>/dev/null; }
[ -f "$OUT/data/manifest.csv" ] || "$BIN" data generate --kind telemanip --operators 10 --episodes 20 --seed 0 --out "$OUT/data"
[ -f "$OUT/intent-attention/checkpoint.safetensors" ] \
  || "$BIN" train intent --model attention --data "$OUT/data" --out "$OUT/intent-attention" --force
policies=()
for s in $SEEDS; do
  run="$OUT/dagger-telemanip-$s"
  finished "$run" 12 || "$BIN" train dagger --config assets/configs/dagger_telemanip.toml --seed "$s" --out "$run" --force
  policies+=(--policy "$run/best")
done
first_seed=${SEEDS%% *}
run="$OUT/dagger-oracle-telemanip-$first_seed"
if ! finished "$run" 12; then
  sed 's/^teacher = "oracle-lead"/teacher = "oracle"/' assets/configs/dagger_telemanip.toml > "$OUT/dagger_telemanip_oracle.toml"
  "$BIN" train dagger --config "$OUT/dagger_telemanip_oracle.toml" --seed "$first_seed" --out "$run" --force
fi
policies+=(--policy "$run/best")
for first in 1000 7000; do
  "$BIN" eval-controllers --task telemanip --config assets/configs/telemanip_delay70.toml \
    --controller naive --controller oracle --controller oracle-lead \
    --policy "$OUT/intent-attention" "${policies[@]}" \
    --episodes 100 --seed "$first" --json > "$OUT/eval-telemanip-$first.json"
done
python3 scripts/imitation_table.py telemanip "$OUT"
