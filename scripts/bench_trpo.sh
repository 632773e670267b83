#!/usr/bin/env bash
# The TRPO update benchmark (docs/algorithms/infogail.md): one TRPO update of ours against sb3-contrib's on
# the same sizes, in one invocation (scripts/bench_trpo.py). The baselines' venv is .venv-bench
# (scripts/bench_venv.sh). Arguments go to scripts/bench_trpo.py (--repeats N, --json).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh >/dev/null
cargo build --release --quiet
source scripts/bench_venv.sh
exec "$PY" scripts/bench_trpo.py "$@"
