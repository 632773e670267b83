#!/usr/bin/env bash
# rustc wrapper (see .cargo/config.toml): fails fast, with one line, when the native stack is missing.
if [ -n "${MUJOCO_DYNAMIC_LINK_DIR:-}" ] && [ ! -e "$MUJOCO_DYNAMIC_LINK_DIR/libmujoco.so" ]; then
  echo "error: hrigym's native stack is missing ($MUJOCO_DYNAMIC_LINK_DIR/libmujoco.so): run scripts/setup.sh" >&2
  exit 1
fi
if [ -n "${LIBTORCH:-}" ] && [ ! -e "$LIBTORCH/lib/libtorch_cpu.so" ]; then
  echo "error: hrigym's native stack is missing ($LIBTORCH/lib/libtorch_cpu.so): run scripts/setup.sh" >&2
  exit 1
fi
exec "$@"
