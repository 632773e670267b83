# Sourced by scripts/bench_rl.sh and scripts/bench_trpo.sh: prepares .venv-bench (ignored), the
# benchmarks' own venv, and sets PY to its interpreter. SB3 and sb3-contrib need Python torch,
# which the project's CPU-only venv (.venv: libtorch for tch, no CUDA wheels) cannot import, so the
# baselines keep PyPI's torch with its dependencies (~5 GB, once), stable-baselines3 2.9.2,
# sb3-contrib 2.9.2, Gymnasium 1.4 and this package (`pip install .`) here.
VENV=.venv-bench
PY="$VENV/bin/python"
if ! "$PY" -c "import torch, stable_baselines3, sb3_contrib, hrigym" 2>/dev/null; then
  echo "[bench] preparing $VENV (PyPI torch with its CUDA wheels, SB3, sb3-contrib, this package)" >&2
  [ -x "$PY" ] || python3 -m venv "$VENV"
  "$PY" -m pip install --disable-pip-version-check -q "torch==2.13.0" "stable-baselines3==2.9.2" \
    "sb3-contrib==2.9.2" "gymnasium==1.4.*" "mujoco==3.17.0" "maturin>=1.16,<2"
  "$PY" -m pip install --disable-pip-version-check -q .
fi
