#!/usr/bin/env bash
# PPO and TRPO training under the default and fast physics presets (docs/algorithms/ppo.md,
# "Where a training run's time goes"): each config of reports/configs/2026-12-24-physics/
# (bench_rl.sh's settings, 20 480 env steps of r2h) trained REPEATS times in turn; prints each
# run's wall time (start-up included) and the shares `train` reports.
#
#   scripts/bench_train_physics.sh [REPEATS]   (default 3)
set -euo pipefail
cd "$(dirname "$0")/.."
REPEATS=${1:-3}
cargo build --release -q
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
for r in $(seq "$REPEATS"); do
  for cfg in reports/configs/2026-12-24-physics/*.toml; do
    name=$(basename "$cfg" .toml)
    t0=$(date +%s.%N)
    shares=$(target/release/hrigym train "${name%%_*}" --config "$cfg" --out "$WORK/$name" --force |
      sed -n 's/^wall time of rollouts and updates: //p')
    t1=$(date +%s.%N)
    awk -v n="$name" -v r="$r" -v a="$t0" -v b="$t1" -v s="$shares" 'BEGIN { printf "%s repeat %s: wall %.2f s; %s\n", n, r, b - a, s }'
  done
done
