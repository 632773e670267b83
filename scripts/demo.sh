#!/usr/bin/env bash
# The main job (README): set up, build, render the scene to an MP4 and print where it is.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh
cargo build --release --quiet
mkdir -p out
./target/release/hrigym render --scene assets/scene.xml --camera front --seconds 3 --fps 30 \
  --width 640 --height 480 --out out/scene.mp4
echo "demo video: $(pwd)/out/scene.mp4"
