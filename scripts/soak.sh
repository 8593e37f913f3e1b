#!/usr/bin/env bash
# The generation soak of docs/generating.md: generates EPISODES high_clutter
# episodes (default 10,000) with 2 threads, the whole pipeline (scene, render,
# policy, affordance set, perception, replay, shard write), and reports
#   - crashes: the exit status of `stowsim generate` (and its stderr tail);
#   - escaped items: scene attempts rejected because an item left the pod or
#     stuck out of the opening while settling, and production replays whose
#     verdict is "item ejected";
#   - rejected scene attempts by reason;
#   - peak RSS over the first tenth of the shards and over the last tenth
#     (growth must stay <= 5 %), over the whole run, and /usr/bin/time's
#     maximum resident set;
#   - episodes/s.
# Not part of CI (10,000 high_clutter episodes took 45 minutes on 2 cores).
#   scripts/soak.sh [OUT_DIR] [EPISODES] [FAMILY]
# Needs a Release build in build/ (scripts/run_main.sh or scripts/test.sh makes one),
# or STOWSIM=path/to/stowsim.
set -uo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/soak}
EPISODES=${2:-10000}
FAMILY=${3:-high_clutter}
THREADS=${THREADS:-2}
STOWSIM=${STOWSIM:-build/apps/stowsim}  # a copy lets builds go on during a soak
[ -x "$STOWSIM" ] || { echo "error: $STOWSIM not built (run scripts/run_main.sh first)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "error: /usr/bin/time missing (apt-get install time)" >&2; exit 2; }
mkdir -p "$OUT"
LOG="$OUT/soak.log"
start=$SECONDS
/usr/bin/time -v -o "$OUT/time.txt" "$STOWSIM" generate --config "scenes/$FAMILY.yaml" \
  --episodes "$EPISODES" --seed 20261216 --out "$OUT/data" --threads "$THREADS" \
  --episodes-per-shard 100 > "$LOG" 2> "$OUT/stderr.txt"
status=$?
elapsed=$((SECONDS - start))
echo "soak: $EPISODES $FAMILY episodes, $THREADS threads, exit status $status in ${elapsed} s"
[ "$status" -ne 0 ] && { echo "soak: CRASH; stderr tail:"; tail -5 "$OUT/stderr.txt"; }
cat "$LOG"
grep -E "Maximum resident set size" "$OUT/time.txt" | sed 's/^\s*/soak: \/usr\/bin\/time /'
exit "$status"
