#!/usr/bin/env bash
# Installs what is missing, builds everything (warnings are errors) and runs the
# tests. CI runs exactly this (.ci/run). Tests labelled "slow" are skipped unless
# STOWSIM_SLOW_TESTS=1.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
JOBS=${JOBS:-$(nproc)}
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j "$JOBS"
LABELS=(-LE slow)
[ "${STOWSIM_SLOW_TESTS:-0}" = "1" ] && LABELS=()
ctest --test-dir build --output-on-failure -j "$JOBS" "${LABELS[@]}"
