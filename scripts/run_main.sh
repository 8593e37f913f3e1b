#!/usr/bin/env bash
# The main job on the small built-in default: install what is missing, build,
# then `stowsim demo`: generate train and test sets, train VulcanVoxel on the
# CPU, predict on the held-out set, evaluate (static cost + physics replay),
# write the report and print the main table. A rerun resumes.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build --target stowsim
OUT=${STOWSIM_OUT:-out/demo}
THREADS=${STOWSIM_THREADS:-$(nproc)}
./build/apps/stowsim demo --out "$OUT" --threads "$THREADS" "$@"
