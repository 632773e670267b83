#!/usr/bin/env bash
# The TRPO update benchmark (README, "InfoGAIL"): one TRPO update of ours against sb3-contrib's on
# the same sizes, in one invocation (scripts/bench_trpo.py). It shares .venv-bench with
# scripts/bench_rl.sh (Python torch and sb3-contrib, which the project's libtorch-only venv lacks).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh >/dev/null
cargo build --release --quiet
VENV=.venv-bench
PY="$VENV/bin/python"
if ! "$PY" -c "import torch, sb3_contrib" 2>/dev/null; then
  echo "[bench_trpo] preparing $VENV (PyPI torch with its CUDA wheels, SB3, sb3-contrib)" >&2
  [ -x "$PY" ] || python3 -m venv "$VENV"
  "$PY" -m pip install --disable-pip-version-check -q "torch==2.13.0" "stable-baselines3==2.9.2" \
    "sb3-contrib==2.9.2" "gymnasium==1.4.*"
fi
exec "$PY" scripts/bench_trpo.py "$@"
