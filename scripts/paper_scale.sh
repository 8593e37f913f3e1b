#!/usr/bin/env bash
# The paper-scale study (issue 34, docs/scaling.md), step by step, resumable:
# run it again after a kill, a reboot or on a fresh clone and it goes on where
# it stopped.
#
#   scripts/paper_scale.sh [--work DIR] [--threads N] [--only STEP...] [--dry-run] [--tiny]
#
#   --work DIR   where data, runs, predictions and reports go (default out/paper-scale);
#                nothing there is committed: it is regenerated from the seeds below
#   --threads N  threads of every command (default 2)
#   --only S     run only the steps whose name starts with S (repeatable), e.g.
#                --only data --only train-vulcanvoxel-2500
#   --dry-run    print the steps and their commands, run nothing
#   --tiny       the same plan at 1/100 of the episodes and at most 2 epochs (a few
#                minutes; what tests/scripts/paper_scale_test.sh runs)
#   environment: STOWSIM (default build/apps/stowsim), SCHEDULE, PATIENCE, LR_PATIENCE,
#                MAX_EPOCHS, LR, PRECISION (the training options of every run, defaults
#                below; PRECISION is --precision, docs/model.md "Precision")
#
# The plan (the issue's item 1 and 5):
#   data      training chunks of the calibrated families (data version 4): the
#             default family in chunks of 780, 1170, 1950 and 3900 episodes and
#             high_clutter in chunks of 220, 330, 550 and 1100, so that the first
#             1, 2, 3 and 4 chunks of each are 1,000, 2,500, 5,000 and 10,000
#             episodes with 22 % high_clutter (the paper's test share of GCU > 0.5);
#             the smaller sizes are prefixes of the larger. The held-out test sets
#             are the baselines recipe's (docs/baselines.md): default 200 on seed
#             3000001, high_clutter 100 on 3000002, test_shift 100 on 3000003.
#             Every chunk's content hashes are checked against
#             scripts/paper_scale.hashes before any training on it (regenerated
#             data must be byte-identical); a chunk without a line there gets one
#             (commit the file).
#   train     VulcanVoxel, Voxel FM Pose and Voxel FM Voxel at 1,000, 2,500, 5,000
#             and 10,000 episodes (the 2,500 point also with training seed 2), RGB FM,
#             PC FM and Voxel FM Voxel (BCE) at 10,000, and the VV Distill student of
#             the 10,000-episode VulcanVoxel. Each run trains to convergence: --schedule, --patience and
#             --max-epochs below (chosen on the validation split; docs/model.md,
#             Convergence). A finished run is a run directory whose stopping rule is
#             met: `stowsim train` on it trains nothing, so rerunning the step is free.
#   export    each run's best epoch, weights only (stowsim export-model of best.vvckpt),
#             into WORK/export/RUN: the form the shipped models take (models/).
#   predict   each run on the three test sets, named "<method> <size>[ s<seed>]" so
#             that one report holds every run (evaluate --pred LABEL=FILE);
#             skipped when the file exists (prediction files are written atomically).
#   report    one `stowsim evaluate` over the three test sets and every prediction file,
#             with bootstrap intervals; redone when a prediction file is newer.
# Each step prints its name, whether it ran or was skipped, and its time; WORK/steps.log
# keeps them.
set -euo pipefail
cd "$(dirname "$0")/.."

WORK=out/paper-scale
THREADS=2
DRY=0
TINY=0
ONLY=()
while [ $# -gt 0 ]; do
  case $1 in
    --help|-h) sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    --work) WORK=${2:?--work needs a directory}; shift ;;
    --threads) THREADS=${2:?--threads needs a number}; shift ;;
    --only) ONLY+=("${2:?--only needs a step name}"); shift ;;
    --dry-run) DRY=1 ;;
    --tiny) TINY=1 ;;
    *) echo "error: paper_scale.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

S=${STOWSIM:-build/apps/stowsim}
PY=/usr/bin/python3  # Debian's, with python3-h5py (the hash check)
SCHEDULE=${SCHEDULE:-constant}  # chosen on the validation split: docs/model.md, Convergence
PATIENCE=${PATIENCE:-8}
LR_PATIENCE=${LR_PATIENCE:-3}
MAX_EPOCHS=${MAX_EPOCHS:-100}
LR=${LR:-1e-3}
PRECISION=${PRECISION:-bf16}  # chosen on the validation split: docs/model.md, Precision
VAL_FRACTION=0.1
HASHES=scripts/paper_scale.hashes
EVAL_REPLAY=()
DIV=1
if [ "$TINY" = 1 ]; then
  DIV=100
  MAX_EPOCHS=2
  VAL_FRACTION=0.5              # 9 episodes at the smallest size: keep some for validation
  EVAL_REPLAY=(--no-replay)     # minutes of physics for a plan check
  HASHES="$WORK/tiny.hashes"    # the tiny plan's own, never the committed file
fi
if [ "$DRY" = 0 ]; then
  [ -x "$S" ] || { echo "error: $S not built (scripts/run_main.sh or scripts/test.sh builds it)" >&2; exit 2; }
  mkdir -p "$WORK"
fi

# Chunks: name config seed episodes (before --tiny's division).
CHUNKS=(
  "default-1 default 34000001 780"
  "default-2 default 34000002 1170"
  "default-3 default 34000003 1950"
  "default-4 default 34000004 3900"
  "hc-1 high_clutter 34000011 220"
  "hc-2 high_clutter 34000012 330"
  "hc-3 high_clutter 34000013 550"
  "hc-4 high_clutter 34000014 1100"
)
TESTS=("test default 3000001 200" "test_hc high_clutter 3000002 100" "test_shift test_shift 3000003 100")
SIZES=(1000 2500 5000 10000)

wanted() {  # step name
  [ ${#ONLY[@]} -eq 0 ] && return 0
  local o
  for o in "${ONLY[@]}"; do [[ $1 == "$o"* ]] && return 0; done
  return 1
}

# step NAME DONE_TEST CMD...: runs CMD unless DONE_TEST (a shell condition) holds.
step() {
  local name=$1 done_test=$2
  shift 2
  wanted "$name" || return 0
  if [ "$DRY" = 1 ]; then
    echo "step $name: $*"
    return 0
  fi
  if eval "$done_test"; then
    echo "step $name: done before, skipped" | tee -a "$WORK/steps.log"
    return 0
  fi
  local t0=$SECONDS
  echo "step $name: $*"
  "$@"
  echo "step $name: ran in $((SECONDS - t0)) s" | tee -a "$WORK/steps.log"
}

episodes() { echo $(($1 / DIV > 2 ? $1 / DIV : 2)); }

# The content hashes of a dataset, in shard and episode order, as one SHA-256.
digest() {
  $PY - "$1" <<'EOF'
import glob, hashlib, sys
import h5py
h = hashlib.sha256()
for path in sorted(glob.glob(sys.argv[1] + "/shard-*.h5")):
    with h5py.File(path, "r") as f:
        for name in sorted(f["episodes"]):
            h.update(f["episodes"][name].attrs["content_hash"].encode() + b"\n")
print(h.hexdigest())
EOF
}

# Holds a generated chunk's digest against HASHES, or records it there.
check_hashes() {  # chunk dir
  local name=$1 dir=$2 got want
  got=$(digest "$dir")
  want=$(awk -v n="$name" '$1 == n { print $2 }' "$HASHES" 2>/dev/null || true)
  if [ -z "$want" ]; then
    echo "$name $got" >> "$HASHES"
    echo "hashes: $name recorded in $HASHES ($got); commit it"
  elif [ "$want" != "$got" ]; then
    echo "error: $dir: content hashes digest = $got, $HASHES says $want: the regenerated data" \
         "differs (another stowsim or data version?); train on it only after finding why" >&2
    exit 1
  else
    echo "hashes: $name matches $HASHES"
  fi
}

# ---------------------------------------------------------------- data
for c in "${CHUNKS[@]}" "${TESTS[@]}"; do
  read -r name family seed n <<< "$c"
  dir="$WORK/data/$name"
  replay=--no-replay
  [[ $name == test* ]] && replay=
  # shellcheck disable=SC2086
  step "data-$name" "[ -f '$dir/.complete' ]" \
    bash -c "'$S' generate --config scenes/$family.yaml --episodes $(episodes "$n") --seed $seed \
      --out '$dir' --threads $THREADS --quiet $replay && touch '$dir/.complete'"
  if [ "$DRY" = 0 ] && wanted "data-$name" && [ -f "$dir/.complete" ] && [[ $name != test* ]]; then
    check_hashes "$name" "$dir"
  fi
done

# ---------------------------------------------------------------- runs
# The --data flags of the first K chunks of each family.
data_of_size() {  # size
  local k i args=""
  case $1 in 1000) k=1 ;; 2500) k=2 ;; 5000) k=3 ;; 10000) k=4 ;; esac
  for i in $(seq 1 "$k"); do args+=" --data $WORK/data/default-$i --data $WORK/data/hc-$i"; done
  echo "$args"
}

label() {  # method size seed
  local name
  case $1 in
    vulcanvoxel) name="VulcanVoxel" ;; voxel-fm-pose) name="Voxel FM Pose" ;;
    voxel-fm-voxel) name="Voxel FM Voxel" ;; voxel-fm-voxel-bce) name="Voxel FM Voxel (BCE)" ;;
    rgb-fm) name="RGB FM" ;; pc-fm) name="PC FM" ;;
    vv-distill) name="VV Distill" ;;
  esac
  [ "$3" = 1 ] && echo "$name $2" || echo "$name $2 s$3"
}

TRAIN_FLAGS="--max-epochs $MAX_EPOCHS --schedule $SCHEDULE --patience $PATIENCE --lr-patience $LR_PATIENCE --lr $LR --precision $PRECISION --val-fraction $VAL_FRACTION --threads $THREADS --quiet"
# The run is finished when its last line says so; train prints it again at no cost.
finished() { [ -f "$1/finished" ]; }

run_one() {  # method size seed
  local m=$1 n=$2 seed=$3 run="$WORK/runs/$1-$2-s$3"
  # shellcheck disable=SC2086,SC2046
  if [ "$m" = vv-distill ]; then  # taught by the best epoch of the VulcanVoxel run
    step "train-$m-$n-s$seed" "finished '$run'" bash -c "'$S' distill --teacher '$WORK/export/vulcanvoxel-$n-s1' $(data_of_size "$n") --out '$run' $TRAIN_FLAGS --seed $seed && touch '$run/finished'"
  else
    step "train-$m-$n-s$seed" "finished '$run'" bash -c "'$S' train --method $m $(data_of_size "$n") --out '$run' $TRAIN_FLAGS --seed $seed && touch '$run/finished'"
  fi
  # The best epoch's weights (best.vvckpt; the last epoch's without a validation loss).
  step "export-$m-$n-s$seed" "[ -f '$WORK/export/$m-$n-s$seed/checkpoint.vvckpt' ]" \
    bash -c "best='$run/best.vvckpt'; [ -f \"\$best\" ] || best='$run'; '$S' export-model \"\$best\" --out '$WORK/export/$m-$n-s$seed'"
  local t
  for t in test test_hc test_shift; do
    step "predict-$m-$n-s$seed-$t" "[ -f '$WORK/preds/$m-$n-s${seed}_$t.h5' ]" \
      "$S" predict --model "$WORK/export/$m-$n-s$seed" --data "$WORK/data/$t" \
      --name "$(label "$m" "$n" "$seed")" --out "$WORK/preds/$m-$n-s${seed}_$t.h5" \
      --threads "$THREADS" --quiet
  done
}

for n in "${SIZES[@]}"; do
  for m in vulcanvoxel voxel-fm-pose voxel-fm-voxel; do
    run_one "$m" "$n" 1
    [ "$n" = 2500 ] && run_one "$m" "$n" 2
  done
done
for m in rgb-fm pc-fm voxel-fm-voxel-bce vv-distill; do run_one "$m" 10000 1; done

# ---------------------------------------------------------------- report
report="$WORK/report"
newest_pred_after_report() {
  [ -f "$report/metrics.json" ] || return 1
  [ -z "$(find "$WORK/preds" -name '*.h5' -newer "$report/metrics.json" 2>/dev/null)" ]
}
preds=()
if [ -d "$WORK/preds" ]; then
  for f in "$WORK"/preds/*.h5; do [ -e "$f" ] && preds+=(--pred "$f"); done
fi
step report "newest_pred_after_report" \
  "$S" evaluate --data "$WORK/data/test" --data "$WORK/data/test_hc" --data "$WORK/data/test_shift" \
  "${preds[@]}" "${EVAL_REPLAY[@]}" --out "$report" --threads "$THREADS" --quiet
[ "$DRY" = 1 ] || echo "paper_scale: done; report $report/index.html, steps $WORK/steps.log"
