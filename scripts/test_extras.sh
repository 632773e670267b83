#!/usr/bin/env bash
# Each optional extra installs what its entry point needs: the hrigym wheel is built once, then for
# every extra named a fresh venv gets `pip install WHEEL[EXTRA]` and nothing else, and the extra's
# entry point runs in it from outside the checkout (so nothing of the project's own venv leaks in):
#   minari  python -m hrigym.minari (3 oracle episodes), read back with minari.load_dataset and
#           recover_environment()
#   test    pytest on the envs' tests (tests/python/test_envs.py -k "spaces or video")
#   ray     scripts/bench_ray.py --steps 200 (Ray actors stepping the native env)
#   rllib   examples/rllib_ppo.py --iterations 1 (downloads PyTorch, ~2.7 GB: run by hand)
# Usage: scripts/test_extras.sh EXTRA...   (test.sh runs: minari)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$PWD"
[ "$#" -gt 0 ] || { echo "usage: scripts/test_extras.sh EXTRA... (minari, test, ray, rllib)" >&2; exit 2; }
for extra in "$@"; do
  case "$extra" in
    minari | test | ray | rllib) ;;
    *) echo "test_extras.sh: unknown extra '$extra' (expected minari, test, ray or rllib)" >&2; exit 2 ;;
  esac
done
WORK="$(mktemp -d "${TMPDIR:-/tmp}/hrigym-extras.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT
echo "== building the hrigym wheel"
PATH="$ROOT/.venv/bin:$PATH" .venv/bin/python -m pip wheel -q --no-deps --no-build-isolation \
  --disable-pip-version-check -w "$WORK/dist" . 2>&1 | { grep -v "does not provide the extra" || true; }
WHEEL="$(ls "$WORK"/dist/hrigym-*.whl)"
for extra in "$@"; do
  echo "== extra [$extra]: a fresh venv with hrigym[$extra] only"
  V="$WORK/venv-$extra"
  python3 -m venv "$V"
  "$V/bin/python" -m pip install -q --disable-pip-version-check "$WHEEL[$extra]"
  RUN="$WORK/run-$extra"
  mkdir -p "$RUN"
  cd "$RUN"
  case "$extra" in
    minari)
      "$V/bin/python" -m hrigym.minari --task handover-r2h --policy oracle --episodes 3 \
        --dataset-id hrigym/handover-r2h/extras-test-v0 --data-path "$RUN/data"
      MINARI_DATASETS_PATH="$RUN/data" "$V/bin/python" -c '
import minari
ds = minari.load_dataset("hrigym/handover-r2h/extras-test-v0")
assert ds.total_episodes == 3, ds.total_episodes
env = ds.recover_environment()
env.reset(seed=0)
print(f"minari: {ds.total_episodes} episodes, {ds.total_steps} steps read back; env recovered")
'
      ;;
    test)
      "$V/bin/python" -m pytest -q -p no:cacheprovider "$ROOT/tests/python/test_envs.py" -k "spaces or video"
      ;;
    ray)
      "$V/bin/python" "$ROOT/scripts/bench_ray.py" --steps 200
      ;;
    rllib)
      "$V/bin/python" "$ROOT/examples/rllib_ppo.py" --iterations 1
      ;;
  esac
  cd "$ROOT"
  rm -rf "$V" "$RUN"
done
echo "== extras ok: $*"
