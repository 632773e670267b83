#!/usr/bin/env bash
# Installs hrigym's native stack into ignored, project-local folders. Idempotent: a second run only
# checks what is there and finishes in seconds.
#
#   vendor/mujoco/lib/libmujoco.so.3.17.0 (+ libmujoco.so)  from the PyPI wheel mujoco==3.17.0
#   .venv/                                                  Python venv: CPU-only torch==2.13.0 (for tch 0.26),
#                                                           mujoco==3.17.0 and numpy (benchmark baselines),
#                                                           maturin, gymnasium 1.4, pytest, moviepy (Python face),
#                                                           tensorboard (its reader checks our event files)
#   Debian packages (only when missing): ffmpeg (H.264 encode + ffprobe), EGL/Mesa for headless rendering,
#                                           fontconfig + DejaVu fonts (text in the PNG plots),
#                                           protobuf-compiler (tboard's build writes TensorBoard events)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

MUJOCO_VERSION=3.17.0
TORCH_VERSION=2.13.0
VENV="$ROOT/.venv"
PY="$VENV/bin/python"
MJ_LIB_DIR="$ROOT/vendor/mujoco/lib"
STAMP="$VENV/.hrigym-stack"
WANT_STAMP="mujoco=$MUJOCO_VERSION torch=$TORCH_VERSION v2"

say() { printf '[setup] %s\n' "$*"; }
die() { printf '[setup] error: %s\n' "$*" >&2; exit 1; }

# --- Debian packages -------------------------------------------------------------------------------
need_pkgs=()
for pkg in ffmpeg libegl1 libegl-mesa0 libgl1-mesa-dri libgl1 libfontconfig1-dev fonts-dejavu-core protobuf-compiler python3-venv; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    need_pkgs+=("$pkg")
  fi
done
# python3-venv is only needed when the interpreter on PATH cannot make a venv by itself.
if python3 -c 'import venv, ensurepip' 2>/dev/null; then
  need_pkgs=("${need_pkgs[@]/python3-venv/}")
fi
read -r -a need_pkgs <<<"${need_pkgs[*]:-}"
if [ "${#need_pkgs[@]}" -gt 0 ]; then
  say "installing Debian packages: ${need_pkgs[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq || die "apt-get update failed (Debian package index unreachable?)"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need_pkgs[@]}" >/dev/null \
    || die "apt-get install ${need_pkgs[*]} failed"
fi

# --- Python venv with torch (CPU) and mujoco ---------------------------------------------------------
if [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$WANT_STAMP" ] && [ -x "$PY" ]; then
  say "venv ok ($WANT_STAMP)"
else
  say "creating venv $VENV"
  rm -rf "$VENV"
  python3 -m venv "$VENV" || die "python3 -m venv failed"
  PIP=("$PY" -m pip install --disable-pip-version-check -q)
  say "installing torch==$TORCH_VERSION (CPU libraries only, ~1.4 GB)"
  # The CUDA-free route: torch without its CUDA wheels, plus the two small CUDA runtime libraries that
  # libtorch_cpu links against. pip's resolver complains about the rest and still exits 0.
  "${PIP[@]}" --no-deps "torch==$TORCH_VERSION" 'nvidia-cuda-runtime==13.0.96.*' 'nvidia-cuda-cupti==13.0.85.*' 2>&1 \
    | { grep -v -E "dependency resolver|dependency conflicts|^torch .* requires" || true; }
  [ -f "$VENV/lib/python3.11/site-packages/torch/lib/libtorch_cpu.so" ] \
    || die "download of torch==$TORCH_VERSION from PyPI failed (libtorch_cpu.so missing)"
  say "installing mujoco==$MUJOCO_VERSION, numpy and torch's pure-Python deps"
  "${PIP[@]}" "mujoco==$MUJOCO_VERSION" numpy filelock typing-extensions sympy networkx jinja2 fsspec \
    "maturin>=1.16,<2" "gymnasium==1.4.*" pytest moviepy 2>&1 \
    | { grep -v -E "dependency resolver|dependency conflicts|^torch .* requires" || true; }
  "$PY" -c "import mujoco, numpy; assert mujoco.__version__ == '$MUJOCO_VERSION'" \
    || die "download of mujoco==$MUJOCO_VERSION / numpy from PyPI failed (see pip's message above)"
  echo "$WANT_STAMP" >"$STAMP"
fi

# TensorBoard reads the run folders' event files in the Python tests (its own reader, not ours).
if ! "$PY" -c 'import tensorboard' 2>/dev/null; then
  say "installing tensorboard"
  "$PY" -m pip install --disable-pip-version-check -q "tensorboard==2.21.*" \
    || die "download of tensorboard from PyPI failed (see pip's message above)"
fi

SITE="$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"

# --- libmujoco out of the wheel --------------------------------------------------------------------
if [ -f "$MJ_LIB_DIR/libmujoco.so.$MUJOCO_VERSION" ] && [ -L "$MJ_LIB_DIR/libmujoco.so" ]; then
  say "libmujoco ok ($MJ_LIB_DIR)"
else
  src="$SITE/mujoco/libmujoco.so.$MUJOCO_VERSION"
  [ -f "$src" ] || die "libmujoco.so.$MUJOCO_VERSION not found in the mujoco wheel at $src"
  mkdir -p "$MJ_LIB_DIR"
  cp "$src" "$MJ_LIB_DIR/.libmujoco.tmp"
  mv "$MJ_LIB_DIR/.libmujoco.tmp" "$MJ_LIB_DIR/libmujoco.so.$MUJOCO_VERSION"
  ln -sfn "libmujoco.so.$MUJOCO_VERSION" "$MJ_LIB_DIR/libmujoco.so"
  say "libmujoco installed in $MJ_LIB_DIR"
fi

[ -f "$SITE/torch/lib/libtorch_cpu.so" ] || die "libtorch missing in $SITE/torch (delete .venv and rerun)"
# A fixed path for LIBTORCH (.cargo/config.toml), whatever the Python minor version is.
if [ "$(readlink vendor/libtorch 2>/dev/null)" != "$SITE/torch" ]; then
  ln -sfn "$SITE/torch" vendor/libtorch
fi
say "native stack ready: MUJOCO_DYNAMIC_LINK_DIR=$MJ_LIB_DIR LIBTORCH=$ROOT/vendor/libtorch"
