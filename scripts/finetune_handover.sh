#!/usr/bin/env bash
# PPO fine-tuning of the DAgger students of scripts/imitation_handover.sh, against the students:
# the fine-tuning table of docs/algorithms/dagger.md.
#
#   scripts/finetune_handover.sh [--students DIR] [--out DIR] [--seeds "1 2 3"]
#                                [--tasks "handover-r2h"] [--config FILE]
#
# Per task and training seed: `train ppo --init STUDENTS/dagger-TASK-SEED/best` with --config
# (default assets/configs/ppo_finetune_handover.toml; a run already in OUT is resumed, which
# ends at once when it is finished), then 100 episodes on seeds 1000-1099 and 7000-7099 of
# oracle, reactive, each student's best/ and each fine-tuned run's best/ (chosen on the runs'
# own evaluation seeds 5000-5029). Prints each method's success, time, contact, drop and palm
# jerk: median and range over the training seeds.
set -euo pipefail
cd "$(dirname "$0")/.."
STUDENTS=out/imitation
OUT=out/finetune
SEEDS="1 2 3"
TASKS="handover-r2h"
CONFIG=assets/configs/ppo_finetune_handover.toml
while [ $# -gt 0 ]; do
  case "$1" in
    --students) STUDENTS=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    --tasks) TASKS=$2; shift 2 ;;
    --config) CONFIG=$2; shift 2 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
cargo build --release -q
BIN=target/release/hrigym
mkdir -p "$OUT"
for task in $TASKS; do
  policies=()
  for s in $SEEDS; do
    student="$STUDENTS/dagger-$task-$s/best"
    policies+=(--policy "$student")
  done
  for s in $SEEDS; do
    run="$OUT/ppo-ft-$task-$s"
    if [ -f "$run/checkpoint.safetensors" ]; then
      "$BIN" train ppo --resume "$run"
    else
      "$BIN" train ppo --config "$CONFIG" --task "$task" --seed "$s" \
        --init "$STUDENTS/dagger-$task-$s/best" --out "$run" --force
    fi
    policies+=(--policy "$run/best")
  done
  for first in 1000 7000; do
    "$BIN" eval-controllers --task "$task" --controller oracle --controller reactive \
      "${policies[@]}" --episodes 100 --seed "$first" --json > "$OUT/eval-$task-$first.json"
  done
done
python3 scripts/imitation_table.py handover "$OUT" $TASKS
