#!/usr/bin/env bash
# The replay calibration of docs/replay.md: static validity x replay outcome per
# strategy for (a) the production trajectories, (b) the lowest-cost true line
# and (c) a random true line per episode, on held-out default and high_clutter
# episodes. Not part of CI (about 10 minutes with 2 threads on 2 cores).
#   scripts/replay_calibration.sh [OUT_DIR] [DEFAULT_EPISODES] [HIGH_CLUTTER_EPISODES]
# Needs a Release build in build/ (scripts/run_main.sh or scripts/test.sh makes one).
# Writes OUT_DIR/<family>/{production,best,random}.csv (+ .agreement.csv/.json)
# and prints each run's summary with its per-strategy confusion matrix.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/replay-calibration}
DEFAULT_EPISODES=${2:-200}
HC_EPISODES=${3:-100}
THREADS=${THREADS:-2}
STOWSIM=build/apps/stowsim
[ -x "$STOWSIM" ] || { echo "error: $STOWSIM not built (run scripts/run_main.sh first)" >&2; exit 2; }

run_family() {  # family yaml, episodes, seed
  local family=$1 episodes=$2 seed=$3
  local dir="$OUT/$family"
  mkdir -p "$dir"
  # Held-out seeds: the demo's test split uses base seed 1000004.
  "$STOWSIM" generate --config "scenes/$family.yaml" --episodes "$episodes" --seed "$seed" \
    --out "$dir/data" --threads "$THREADS" --no-perception --quiet
  for what in production best random; do
    local extra=()
    [ "$what" != production ] && extra=(--oracle "$what")
    echo "== $family: $what"
    "$STOWSIM" replay --data "$dir/data" "${extra[@]}" --threads "$THREADS" \
      --out "$dir/$what.csv" | sed -n '/: production trajectories\|: the .* true line/,$p' |
      sed '/^disagreeing episodes:/,$d'
  done
}

run_family default "$DEFAULT_EPISODES" 1000004
run_family high_clutter "$HC_EPISODES" 2000004
