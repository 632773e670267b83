#!/usr/bin/env bash
# Equal outcomes across the physics presets: oracle, reactive, ebip and kalman-ca on each handover
# task and naive and oracle on telemanip, on the same seeds under each preset; prints each
# outcome with its 95 % interval under the first preset and whether every other preset's value
# lies inside it (the table of docs/benchmarks.md, "Cheaper physics").
#
#   scripts/physics_outcomes.sh [--out DIR] [--episodes N] [--seed S] [--physics "default filtered fast"]
#                               [--bip-dir DIR]
#
# The bip runs that ebip and kalman-ca read are trained once, under the default physics (the
# human they learn is kinematic, the same under every preset), in DIR or read from --bip-dir
# (its bip-TASK folders). A finished evaluation in DIR is reused.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=out/physics_outcomes
EPISODES=200
SEED=2000
PHYSICS="default filtered fast"
BIP_DIR=
while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUT=$2; shift 2 ;;
    --episodes) EPISODES=$2; shift 2 ;;
    --seed) SEED=$2; shift 2 ;;
    --physics) PHYSICS=$2; shift 2 ;;
    --bip-dir) BIP_DIR=$2; shift 2 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
BIP_DIR=${BIP_DIR:-$OUT}
# HRIGYM_BIN: a built binary to use instead of building this checkout.
if [ -n "${HRIGYM_BIN:-}" ]; then BIN=$HRIGYM_BIN; else cargo build --release -q; BIN=target/release/hrigym; fi
mkdir -p "$OUT"
for task in handover-h2r handover-r2h; do
  [ -f "$BIP_DIR/bip-$task/checkpoint.safetensors" ] ||
    "$BIN" train bip --task "$task" --out "$BIP_DIR/bip-$task" --force
done
for p in $PHYSICS; do
  mkdir -p "$OUT/$p"
  echo "physics = \"$p\"" > "$OUT/$p/task.toml"
  for task in handover-h2r handover-r2h telemanip; do
    [ -f "$OUT/$p/$task/episodes.jsonl" ] && continue
    if [ "$task" = telemanip ]; then
      drivers=(--controller naive --controller oracle)
    else
      drivers=(--controller oracle --controller reactive --controller ebip --controller kalman-ca
        --policy-run "$BIP_DIR/bip-$task")
    fi
    echo "[physics_outcomes] $p $task" >&2
    "$BIN" eval-controllers --task "$task" --config "$OUT/$p/task.toml" "${drivers[@]}" \
      --episodes "$EPISODES" --seed "$SEED" --out "$OUT/$p/$task" > /dev/null
  done
done
python3 scripts/physics_outcomes.py "$OUT" $PHYSICS
