#!/usr/bin/env bash
# RL quality parity (docs/algorithms/ppo.md): SB3 PPO against `hrigym train ppo` at the same budget, 3 seeds.
# The baselines' venv is .venv-bench (scripts/bench_venv.sh); this package is reinstalled there so
# its Python policies match the checkout. Arguments go to scripts/bench_rl_parity.py.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh >/dev/null
cargo build --release --quiet
source scripts/bench_venv.sh
"$PY" -m pip install --disable-pip-version-check -q --force-reinstall --no-deps .
exec "$PY" scripts/bench_rl_parity.py "$@"
