#!/usr/bin/env bash
# The test command (README): set up the native stack, check formatting and lints, run every test.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh
echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy -D warnings"
cargo clippy --workspace --all-targets --quiet -- -D warnings
# The build the Python extension links: hrigym-agents without libtorch.
cargo clippy -p hrigym-agents --no-default-features --quiet -- -D warnings
echo "== cargo doc (warnings are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --workspace --quiet
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps -p hrigym-agents --no-default-features --quiet
echo "== cargo test"
cargo test --workspace
echo "== Python package (pip install ., pytest)"
PATH="$PWD/.venv/bin:$PATH" .venv/bin/python -m pip install -q --no-build-isolation --disable-pip-version-check ".[minari,ray]"
.venv/bin/python -m pytest -q tests/python
echo "== optional extras, each in a fresh venv with nothing else (scripts/test_extras.sh)"
bash scripts/test_extras.sh minari
