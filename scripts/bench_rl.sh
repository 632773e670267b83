#!/usr/bin/env bash
# The RL throughput benchmark (docs/algorithms/ppo.md): Stable-Baselines3 PPO against `hrigym train ppo` on the
# same env and settings, in one invocation. The baselines' venv is .venv-bench (scripts/bench_venv.sh).
# Arguments go to scripts/bench_rl.py (--rollouts N, --repeats N, --json).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh >/dev/null
cargo build --release --quiet
source scripts/bench_venv.sh
exec "$PY" scripts/bench_rl.py "$@"
