#!/usr/bin/env bash
# The main job on the small built-in default: install what is missing, build,
# render one default scene, then generate a small labelled dataset and print
# its summary.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build --target stowsim
OUT=${STOWSIM_OUT:-out}
EPISODES=${STOWSIM_EPISODES:-24}
THREADS=${STOWSIM_THREADS:-$(nproc)}
./build/apps/stowsim scene --config scenes/default.yaml --seed 7 --out "$OUT/scene-default-7"
./build/apps/stowsim generate --config scenes/default.yaml --episodes "$EPISODES" \
    --episodes-per-shard 12 --out "$OUT/data-default" --threads "$THREADS"
./build/apps/stowsim inspect "$OUT/data-default"
echo "Scene view: $OUT/scene-default-7/rgb.png; dataset: $OUT/data-default (schema: docs/dataset.md)."
