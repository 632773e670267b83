#!/usr/bin/env bash
# Behaviour cloning and DAgger from the privileged oracle on the handover tasks, against the
# hand-built policies, on two sets of unseen seeds: the table of docs/algorithms/dagger.md.
#
#   scripts/imitation_handover.sh [--out DIR] [--seeds "1 2 3"] [--bc-seeds "1 2 3"]
#                                 [--tasks "handover-r2h handover-h2r"] [--config-dir DIR] [--study]
#
# Per task: a bip run (for ebip), then dagger runs on each training seed and bc runs on each of
# --bc-seeds (default: the same)
# (--config-dir's {bc,dagger}_handover.toml, default assets/configs; a finished run in DIR is reused), then 100 episodes
# on seeds 1000-1099 and 7000-7099 of oracle, reactive, ebip and each run's best/ student
# (chosen on the runs' own evaluation seeds 5000-5029); with --study also 100 episodes on seeds
# 1000-1099 with the study level's human (assets/configs/handover_study.toml; every method as it
# was trained, at the easy level). An evaluation newer than every run it scores is reused.
# Prints, per task and seed set, each method's success, time, contact, drop and palm jerk:
# median and range over the training seeds.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=out/imitation
SEEDS="1 2 3"
BC_SEEDS=
TASKS="handover-r2h handover-h2r"
CONFIGS=assets/configs
STUDY=
while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUT=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    --bc-seeds) BC_SEEDS=$2; shift 2 ;;
    --tasks) TASKS=$2; shift 2 ;;
    --config-dir) CONFIGS=$2; shift 2 ;;
    --study) STUDY=1; shift ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
BC_SEEDS=${BC_SEEDS:-$SEEDS}
cargo build --release -q
BIN=target/release/hrigym
mkdir -p "$OUT"
# A run is finished when its metrics reach the iterations its config asks for.
finished() {
  local n
  n=$(sed -n 's/^iterations *= *\([0-9]*\).*/\1/p' "$2" | head -1)
  [ -f "$1/checkpoint.safetensors" ] && grep -q "\"iteration\":${n:-16}[,}]" "$1/metrics.jsonl" 2>/dev/null
}
for task in $TASKS; do
  [ -f "$OUT/bip-$task/checkpoint.safetensors" ] || "$BIN" train bip --task "$task" --out "$OUT/bip-$task" --force
  policies=()
  runs=("$OUT/bip-$task")
  for algo in bc dagger; do
    seeds=$SEEDS
    [ "$algo" = bc ] && seeds=$BC_SEEDS
    for s in $seeds; do
      run="$OUT/$algo-$task-$s"
      finished "$run" "$CONFIGS/${algo}_handover.toml" || "$BIN" train "$algo" --config "$CONFIGS/${algo}_handover.toml" \
        --task "$task" --seed "$s" --out "$run" --force
      policies+=(--policy "$run/best")
      runs+=("$run")
    done
  done
  sets=("1000" "7000")
  [ -n "$STUDY" ] && sets+=("study-1000")
  for set in "${sets[@]}"; do
    json="$OUT/eval-$task-$set.json"
    fresh=1
    for run in "${runs[@]}"; do
      [ "$json" -nt "$run/checkpoint.safetensors" ] || fresh=
    done
    [ -n "$fresh" ] && continue
    level=()
    [ "${set#study-}" != "$set" ] && level=(--config assets/configs/handover_study.toml)
    "$BIN" eval-controllers --task "$task" --controller oracle --controller reactive \
      --controller ebip --policy-run "$OUT/bip-$task" "${policies[@]}" "${level[@]}" \
      --episodes 100 --seed "${set#study-}" --json > "$json.tmp"
    mv "$json.tmp" "$json"
  done
done
python3 scripts/imitation_table.py handover "$OUT" $TASKS
