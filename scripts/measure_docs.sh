#!/usr/bin/env bash
# Reruns the measured tables of README.md and docs/*.md (issue 36: numbers in
# the docs that stay true) and holds each against the value the doc prints,
# read from the doc itself, so a doc edit without a rerun is caught too.
#
#   scripts/measure_docs.sh [--fast]            (default) the fast tables, minutes on 2 cores
#   scripts/measure_docs.sh --fast --no-replay  the same without the replay calibration (~1 min)
#   scripts/measure_docs.sh --long [RECIPE ...] the long recipes (hours), no comparison
#   scripts/measure_docs.sh --list              every measured table: where, command, tier
#   scripts/measure_docs.sh --no-rerun          compare the outputs already under --out again
#                                               (after a doc edit), running nothing
#   options: --out DIR (default out/measure-docs), --threads N (default 2)
#
# Fast tier (exit 1 if any value is outside the tolerance its doc states):
#   perception  README "Perception": the IoU table, seeds 1-5 of every family, and the
#               held-out rows (build/bench/perception_bench); deterministic, ±0.001.
#               Its ms per scene is printed beside the README's, not judged (machine).
#   replay      docs/replay.md "Calibration" table and the README's agreement figure
#               (scripts/replay_calibration.sh); deterministic: counts identical.
# Long tier (prints where each output goes; compare by hand with the doc named):
#   calibration  docs/generating.md "The final set and its verdicts", README calibration table
#   baselines    docs/baselines.md "The comparison (the recipe)", README comparison table
#   distill      docs/distill.md "The distillation table" (needs the baselines runs)
#   model        docs/model.md "Quality (the issue-5 run)", README VulcanVoxel table
#   soak         docs/generating.md "Soak"
#   speed        the benches behind every speed figure (README "Benchmarks", docs/*)
#
# Needs a Release build in build/ (scripts/run_main.sh or scripts/test.sh makes one).
set -euo pipefail
cd "$(dirname "$0")/.."

PY=/usr/bin/python3
S=build/apps/stowsim
TIER=fast
OUT=out/measure-docs
THREADS=2
REPLAY=1
RERUN=1
RECIPES=()

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; }

while [ $# -gt 0 ]; do
  case $1 in
    --help|-h) usage; exit 0 ;;
    --fast) TIER=fast ;;
    --long) TIER=long ;;
    --list) TIER=list ;;
    --no-replay) REPLAY=0 ;;
    --no-rerun) RERUN=0 ;;
    --out) OUT=${2:?--out needs a directory}; shift ;;
    --threads) THREADS=${2:?--threads needs a number}; shift ;;
    calibration|baselines|distill|model|soak|speed) RECIPES+=("$1") ;;
    *) echo "error: measure_docs.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

if [ "$TIER" = list ]; then
  cat <<'EOF'
table                                         doc                                 tier   tolerance
perception IoU, seeds 1-5, 5 families         README.md Perception                fast   ±0.001 (deterministic)
perception IoU, held-out seeds                README.md Perception                fast   ±0.001 (deterministic)
perception ms per scene                       README.md Perception                fast   printed, not judged (machine)
replay calibration (static x replay)          docs/replay.md Calibration          fast   counts identical, % ±0.05
replay agreement, best line (production)      README.md Status                    fast   ±0.05 points, counts identical
calibration final set, 23 verdicts            docs/generating.md, README.md       long   identical (deterministic); not compared
items placed (final set)                      docs/generating.md pods             long   identical; from the calibration report
policy mix, data version 1                    docs/generating.md policy           --     historical (version 1), not rerun
calibration steps (probe)                     docs/generating.md Calibration      --     historical (tuning record), not rerun
throughput, stage split, soaks                docs/generating.md                  long   machine-dependent ranges; soak: counts identical
VulcanVoxel quality (issue 5)                 docs/model.md, README.md            long   training: not bit-identical across machines
model speed, heap                             docs/model.md, README.md            long   machine-dependent ranges
baselines comparison, reports                 docs/baselines.md, README.md        long   not bit-identical across machines
baselines speed, VFMV samples x steps         docs/baselines.md                   long   speed: machine-dependent
distillation tables, stage times              docs/distill.md                     long   not bit-identical; speed machine-dependent
Python bench                                  docs/python.md                      long   machine-dependent (ratios: targets)
distributed bench                             docs/training.md                    long   machine-dependent
EOF
  exit 0
fi

[ -x "$S" ] || { echo "error: $S not built (run scripts/run_main.sh first)" >&2; exit 2; }
mkdir -p "$OUT"
start=$SECONDS

# ---------------------------------------------------------------- long tier
run_long() {  # recipe
  local d="$OUT/long/$1"
  mkdir -p "$d"
  echo "== long: $1 (output under $d)"
  case $1 in
    calibration)  # docs/generating.md "The final set and its verdicts (reported once)"
      $S generate --config scenes/default.yaml --episodes 500 --seed 33000031 --out "$d/cal4-default" --threads "$THREADS"
      $S generate --config scenes/high_clutter.yaml --episodes 300 --seed 33000042 --out "$d/cal4-high-clutter" --threads "$THREADS"
      $S calibrate --data "$d/cal4-default" --data "$d/cal4-high-clutter" --out "$d/report" --threads "$THREADS"
      echo "compare $d/report/calibration.md with docs/generating.md (final set) and README.md (Calibration)" ;;
    baselines)  # docs/baselines.md "The comparison (the recipe)"
      $S generate --config scenes/default.yaml --episodes 2000 --seed 1 --out "$d/data/train" --threads "$THREADS" --no-replay
      $S generate --config scenes/default.yaml --episodes 200 --seed 3000001 --out "$d/data/test" --threads "$THREADS"
      $S generate --config scenes/high_clutter.yaml --episodes 100 --seed 3000002 --out "$d/data/test_hc" --threads "$THREADS"
      $S generate --config scenes/test_shift.yaml --episodes 100 --seed 3000003 --out "$d/data/test_shift" --threads "$THREADS"
      mkdir -p "$d/preds"
      for m in vulcanvoxel rgb-fm pc-fm voxel-fm-pose voxel-fm-voxel; do
        $S train --method $m --data "$d/data/train" --out "$d/runs/$m" --epochs 15 --lr 1e-3 --threads "$THREADS" --seed 1
        for t in test test_hc test_shift; do
          $S predict --model "$d/runs/$m" --data "$d/data/$t" --out "$d/preds/${m}_$t.h5" --threads "$THREADS"
        done
      done
      local preds=()
      for f in "$d"/preds/*.h5; do preds+=(--pred "$f"); done
      $S evaluate --data "$d/data/test" --data "$d/data/test_hc" --data "$d/data/test_shift" "${preds[@]}" \
        --out "$d/report" --threads "$THREADS"
      echo "compare $d/report/tables.md with docs/baselines.md and README.md (the paper's comparison)" ;;
    distill)  # docs/distill.md "The distillation table (the recipe)"; uses the baselines recipe
      local b="$OUT/long/baselines"
      [ -d "$b/runs/vulcanvoxel" ] || { echo "error: distill needs the baselines recipe's runs in $b (run --long baselines first)" >&2; exit 2; }
      $S distill --teacher "$b/runs/vulcanvoxel" --data "$b/data/train" --out "$d/runs/student" \
        --epochs 15 --lr 1e-3 --threads "$THREADS" --seed 1
      mkdir -p "$d/preds"
      for t in test test_shift; do
        $S predict --model "$d/runs/student" --data "$b/data/$t" --out "$d/preds/vv-distill_$t.h5" --threads "$THREADS"
      done
      $S evaluate --data "$b/data/test" --data "$b/data/test_shift" \
        --pred "$b/preds/vulcanvoxel_test.h5" --pred "$b/preds/vulcanvoxel_test_shift.h5" \
        --pred "$b/preds/rgb-fm_test.h5" --pred "$b/preds/rgb-fm_test_shift.h5" \
        --pred "$d/preds/vv-distill_test.h5" --pred "$d/preds/vv-distill_test_shift.h5" \
        --out "$d/report" --no-replay
      echo "compare $d/report/tables.md with docs/distill.md" ;;
    model)  # docs/model.md "Quality (the issue-5 run)"
      $S generate --config scenes/default.yaml --episodes 2000 --seed 1000 --threads "$THREADS" --out "$d/data/train-a"
      $S generate --config scenes/default.yaml --episodes 2000 --seed 3000 --threads "$THREADS" --no-replay --out "$d/data/train-b"
      $S generate --config scenes/default.yaml --episodes 200 --seed 5000 --threads "$THREADS" --out "$d/data/test"
      $S train --data "$d/data/train-a" --data "$d/data/train-b" --out "$d/runs/vv-4000" --epochs 30 --lr 1e-3 --threads "$THREADS" --seed 1
      $S predict --model "$d/runs/vv-4000" --data "$d/data/test" --k 5 --candidates 100 --out "$d/vv.h5" --threads "$THREADS"
      $S evaluate --data "$d/data/test" --pred "$d/vv.h5" --out "$d/report" --threads "$THREADS"
      echo "compare $d/report/tables.md with docs/model.md (Quality) and README.md (Status)" ;;
    soak)  # docs/generating.md "Soak"
      THREADS=$THREADS scripts/soak.sh "$d" 10000
      echo "compare $d/soak.log with docs/generating.md (Soak)" ;;
    speed)  # machine-dependent: printed for the docs' ranges, never judged
      build/bench/perception_bench | tee "$d/perception_bench.jsonl"
      build/bench/model_bench --threads "$THREADS" | tee "$d/model_bench.jsonl"
      build/bench/scene_bench --scenes 30 | tee "$d/scene_bench.jsonl"
      build/bench/validator_bench | tee "$d/validator_bench.jsonl"
      build/bench/generator_bench --episodes 60 --threads "$THREADS" | tee "$d/generator_bench.jsonl"
      build/bench/replay_bench --scenes 40 | tee "$d/replay_bench.jsonl"
      build/bench/distributed_bench --steps 10 | tee "$d/distributed_bench.jsonl"
      $PY bench/python_bench.py --build build | tee "$d/python_bench.jsonl"
      echo "compare $d/*.jsonl with the speed figures of README.md (Benchmarks) and docs/{model,baselines,distill,generating,python,training}.md" ;;
  esac
}

if [ "$TIER" = long ]; then
  [ ${#RECIPES[@]} -gt 0 ] || RECIPES=(calibration baselines distill model soak speed)
  for r in "${RECIPES[@]}"; do run_long "$r"; done
  echo "long tier done in $((SECONDS - start)) s; outputs under $OUT/long"
  exit 0
fi

# ---------------------------------------------------------------- fast tier
# The documented commands, exactly as the docs print them.
if [ "$RERUN" = 1 ]; then
echo "== perception: build/bench/perception_bench --scenes 1 --repetitions 1 --seeds 5" >&2
build/bench/perception_bench --scenes 1 --repetitions 1 --seeds 5 > "$OUT/perception_seeds1-5.jsonl"
echo "== perception timing: build/bench/perception_bench --no-iou" >&2
build/bench/perception_bench --no-iou > "$OUT/perception_timing.jsonl"
# Held-out rows: the seeds named in the README's held-out table.
heldout=$($PY - <<'EOF'
import re
rows = False
for line in open("README.md"):
    if line.startswith("| held out |"): rows = True; continue
    if rows and line.startswith("|---"): continue
    if rows and not line.startswith("|"): break
    if rows:
        m = re.match(r"\| (\w+), seeds (\d+)–(\d+) \|", line)
        if m: print(m.group(1), m.group(2), int(m.group(3)) - int(m.group(2)) + 1)
EOF
)
: > "$OUT/perception_heldout.jsonl"
while read -r family first n; do
  [ -n "$family" ] || continue
  echo "== perception held out: build/bench/perception_bench --no-timing --family $family --first-seed $first --seeds $n" >&2
  build/bench/perception_bench --no-timing --family "$family" --first-seed "$first" --seeds "$n" \
    >> "$OUT/perception_heldout.jsonl"
done <<< "$heldout"

if [ "$REPLAY" = 1 ]; then
  echo "== replay: THREADS=$THREADS scripts/replay_calibration.sh $OUT/replay-calibration" >&2
  THREADS=$THREADS scripts/replay_calibration.sh "$OUT/replay-calibration" > "$OUT/replay_calibration.log"
fi
fi  # RERUN

set +e
OUT=$OUT REPLAY=$REPLAY $PY - <<'EOF'
import json, os, re, sys

out = os.environ["OUT"]
failures = 0
checked = 0


def report(what, documented, measured, tol, where):
    """One line: measured vs documented; counts a failure outside tol."""
    global failures, checked
    checked += 1
    ok = abs(measured - documented) <= tol + 1e-9
    if not ok:
        failures += 1
    print(f"{'ok  ' if ok else 'FAIL'} {what:58s} doc {documented:>8g}  now {measured:>8.4g}"
          f"  (±{tol:g}, {where})")


def bench(path):
    values = {}
    for line in open(path):
        j = json.loads(line)
        c = j["conditions"]
        key = (j["name"], c.get("family"), c.get("first_seed", 1), c.get("seeds"), c.get("noisy"))
        values[key] = j["value"]
    return values


def table(path, header):
    """The rows (lists of cells) of the Markdown table whose header line starts with header."""
    rows, inside = [], False
    for n, line in enumerate(open(path), 1):
        if line.startswith(header):
            inside = True
            continue
        if inside and line.startswith("|---"):
            continue
        if inside and not line.startswith("|"):
            break
        if inside:
            rows.append((n, [c.strip() for c in line.strip().strip("|").split("|")]))
    if not rows:
        sys.exit(f"error: {path}: no table with header '{header}'")
    return rows


# README "Perception": seeds 1-5 and the held-out rows, noise-free / noisy, ±0.001.
names = ["occupy_iou_grid", "occupy_iou_interior", "object_iou_grid"]
columns = ["O_occupy grid", "O_occupy interior", "O_object"]
iou = bench(f"{out}/perception_seeds1-5.jsonl")
iou.update(bench(f"{out}/perception_heldout.jsonl"))
for header in ("| family | O_occupy, whole grid", "| held out | O_occupy, whole grid"):
    for n, cells in table("README.md", header):
        m = re.match(r"(\w+)(?:, seeds (\d+)–(\d+))?$", cells[0])
        family = m.group(1)
        first, last = (int(m.group(2)), int(m.group(3))) if m.group(2) else (1, 5)
        for name, column, cell in zip(names, columns, cells[1:]):
            for noisy, doc in zip((False, True), cell.split("/")):
                key = (name, family, first, last - first + 1, noisy)
                label = f"{family} s{first}-{last} {column} {'noisy' if noisy else 'clean'}"
                report(label, float(doc), iou[key], 0.001, f"README.md:{n}")

# Speed: printed beside the README's figure, never judged (machine-dependent).
timing = bench(f"{out}/perception_timing.jsonl")
readme = open("README.md").read()
m = re.search(r"voxelization\s+takes\s+about\s+(\d+)\s+ms\s+per\s+scene", readme)
med = timing[("reconstruct_and_voxelize_ms_median", "default", 1, None, True)]
print(f"info reconstruct + voxelize ms/scene (median, 10 scenes)        doc about {m.group(1)}  now {med:.1f}"
      "  (machine-dependent, not judged)")

# docs/replay.md "Calibration" and the README's production agreement.
if os.environ["REPLAY"] == "1":
    what = {"production": "production", "best true line": "best", "random true line": "random"}
    runs = {}
    for n, cells in table("docs/replay.md", "| family | replayed | strategy | n |"):
        family, replayed, strategy = cells[0], cells[1], cells[2]
        path = f"{out}/replay-calibration/{family}/{what[replayed]}.agreement.json"
        runs.setdefault(path, json.load(open(path)))
        s = runs[path]["by_strategy"][strategy]
        c = s["confusion"]
        label = f"{family} {what[replayed]} {strategy}"
        report(label + " n", int(cells[3]), s["episodes"], 0, f"docs/replay.md:{n}")
        for cell, key in zip(cells[5:9], ("valid_success", "valid_failure", "invalid_success",
                                          "invalid_failure")):
            report(f"{label} {key}", int(cell), c[key], 0, f"docs/replay.md:{n}")
        report(label + " success %", float(cells[4].rstrip(" %")), 100 * s["success_rate"], 0.05,
               f"docs/replay.md:{n}")
        report(label + " agreement %", float(cells[9].rstrip(" %")), 100 * s["agreement"], 0.05,
               f"docs/replay.md:{n}")
    m = re.search(r"production\s+poses\s+in\s+([0-9.]+)\s+%\s+of\s+(\d+)\s+default", readme)
    j = json.load(open(f"{out}/replay-calibration/default/production.agreement.json"))
    report("README default production agreement %", float(m.group(1)), 100 * j["agreement"], 0.05,
           "README.md Status")
    report("README default production episodes", int(m.group(2)), j["episodes"], 0,
           "README.md Status")
    m = re.search(r"lowest-cost\s+true\s+line\s+successfully\s+in\s+(\d+)\s+of\s+them", readme)
    j = json.load(open(f"{out}/replay-calibration/default/best.agreement.json"))
    report("README default best true line successes", int(m.group(1)),
           j["verdicts"]["success"], 0, "README.md Status")

print(f"summary: {checked - failures} of {checked} documented values agree, {failures} outside")
sys.exit(1 if failures else 0)
EOF
rc=$?
set -e
echo "fast tier done in $((SECONDS - start)) s (outputs under $OUT)"
exit $rc
