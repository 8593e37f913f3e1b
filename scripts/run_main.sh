#!/usr/bin/env bash
# The main job on the small built-in default: install what is missing, build,
# then generate one default scene and say where its files went.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build --target stowsim
OUT=${STOWSIM_OUT:-out/scene-default-7}
./build/apps/stowsim scene --config scenes/default.yaml --seed 7 --out "$OUT"
echo "Open $OUT/rgb.png for the camera view and $OUT/scene.ply in any mesh viewer."
