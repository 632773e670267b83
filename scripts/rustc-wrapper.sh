#!/usr/bin/env bash
# rustc wrapper (see .cargo/config.toml): fails fast, with one line, when the native stack is missing.
# When libmujoco is missing but the Python that drives the build (maturin sets PYO3_PYTHON; `pip
# install .` puts the `mujoco` wheel in its build environment) has the mujoco wheel, the library is
# taken from there, so `pip install .` needs no separate set-up step.
if [ -n "${MUJOCO_DYNAMIC_LINK_DIR:-}" ] && [ ! -e "$MUJOCO_DYNAMIC_LINK_DIR/libmujoco.so" ]; then
  py="${PYO3_PYTHON:-python3}"
  src="$("$py" -c 'import mujoco, os; print(os.path.dirname(mujoco.__file__))' 2>/dev/null)"
  if [ -n "$src" ] && [ -e "$src/libmujoco.so.3.17.0" ]; then
    # Atomic: build the folder beside the target, then rename it into place (parallel rustc calls).
    tmp="$(mktemp -d "$(dirname "$MUJOCO_DYNAMIC_LINK_DIR")/.lib.XXXXXX" 2>/dev/null || true)"
    if [ -z "$tmp" ]; then
      mkdir -p "$(dirname "$MUJOCO_DYNAMIC_LINK_DIR")"
      tmp="$(mktemp -d "$(dirname "$MUJOCO_DYNAMIC_LINK_DIR")/.lib.XXXXXX")"
    fi
    cp "$src/libmujoco.so.3.17.0" "$tmp/" && ln -s libmujoco.so.3.17.0 "$tmp/libmujoco.so"
    mv -T "$tmp" "$MUJOCO_DYNAMIC_LINK_DIR" 2>/dev/null || rm -rf "$tmp"
  fi
fi
if [ -n "${MUJOCO_DYNAMIC_LINK_DIR:-}" ] && [ ! -e "$MUJOCO_DYNAMIC_LINK_DIR/libmujoco.so" ]; then
  echo "error: hrigym's native stack is missing ($MUJOCO_DYNAMIC_LINK_DIR/libmujoco.so): run scripts/setup.sh" >&2
  exit 1
fi
# libtorch is needed only by crates that build on torch-sys (the agents), not by the Python env.
case "$*" in
  *torch-sys*)
    if [ -n "${LIBTORCH:-}" ] && [ ! -e "$LIBTORCH/lib/libtorch_cpu.so" ]; then
      echo "error: hrigym's native stack is missing ($LIBTORCH/lib/libtorch_cpu.so): run scripts/setup.sh" >&2
      exit 1
    fi
    ;;
esac
exec "$@"
