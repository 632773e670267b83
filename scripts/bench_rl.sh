#!/usr/bin/env bash
# The RL throughput benchmark (README, "PPO"): Stable-Baselines3 PPO against `hrigym train ppo` on the
# same env and settings, in one invocation. SB3 needs Python torch, which the project's CPU-only venv
# (.venv: libtorch for tch, no CUDA wheels) cannot import, so this benchmark keeps its own venv,
# .venv-bench (ignored): PyPI's torch with its dependencies (~5 GB, once), stable-baselines3 2.9.2,
# sb3-contrib 2.9.2, Gymnasium 1.4 and this package (`pip install .`). Arguments go to
# scripts/bench_rl.py (--rollouts N, --repeats N, --json).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh >/dev/null
cargo build --release --quiet
VENV=.venv-bench
PY="$VENV/bin/python"
if ! "$PY" -c "import torch, stable_baselines3, sb3_contrib, hrigym" 2>/dev/null; then
  echo "[bench_rl] preparing $VENV (PyPI torch with its CUDA wheels, SB3, this package)" >&2
  [ -x "$PY" ] || python3 -m venv "$VENV"
  "$PY" -m pip install --disable-pip-version-check -q "torch==2.13.0" "stable-baselines3==2.9.2" \
    "sb3-contrib==2.9.2" "gymnasium==1.4.*" "mujoco==3.17.0" "maturin>=1.16,<2"
  "$PY" -m pip install --disable-pip-version-check -q .
fi
exec "$PY" scripts/bench_rl.py "$@"
