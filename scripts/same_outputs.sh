#!/usr/bin/env bash
# Runs the pipeline's writing commands on a small fixed workload with one
# build's binaries and writes every output under OUT, so that two builds (say,
# before and after a restructuring) can be compared file by file:
#
#   bash scripts/same_outputs.sh OLD_BUILD /tmp/old
#   bash scripts/same_outputs.sh build     /tmp/new
#   bash scripts/same_outputs.sh --compare /tmp/old /tmp/new
#
# BUILD is a build directory (or a copy of one) holding apps/stowsim and
# python/stowsim. What runs: generate (default and high_clutter), train
# VulcanVoxel 1 epoch, predict, evaluate with replay, replay, distill 1 epoch,
# predict with the student, and the docs/python.md examples (their printed
# values). Checkpoints are left out of the comparison (Adam's state is keyed by
# tensor address, log.csv and log.png hold samples/s, the student's teacher.h5
# names the checkpoint's hash); their predictions and log.csv's loss columns
# stand for them. Prediction files' measured inference_ms is set to 0. Needs /usr/bin/python3 with numpy.
set -euo pipefail
PY=/usr/bin/python3

if [[ ${1:-} == --compare ]]; then
  old=$2 new=$3 status=0 count=0 differing=0
  while IFS= read -r -d '' f; do
    rel=${f#"$old"/}
    count=$((count + 1))
    if [[ ! -f $new/$rel ]]; then
      echo "missing in $new: $rel"; status=1; differing=$((differing + 1))
    elif ! cmp -s "$f" "$new/$rel"; then
      echo "differs: $rel"; status=1; differing=$((differing + 1))
    fi
  done < <(find "$old" -type f ! -name '*ckpt' ! -name 'log.csv' ! -name 'log.png' ! -name '*.log' ! -name teacher.h5 -print0 | sort -z)
  extra=$(cd "$new" && find . -type f ! -name '*ckpt' ! -name 'log.csv' ! -name 'log.png' ! -name '*.log' ! -name teacher.h5 | wc -l)
  [[ $extra -eq $count ]] || { echo "file count: $count in $old, $extra in $new"; status=1; }
  echo "identical: $((count - differing)) of $count files"
  exit $status
fi

build=$(cd "$1" && pwd)
out=$2
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$build/apps/stowsim
[[ -x $bin ]] || { echo "error: $bin: no stowsim binary" >&2; exit 2; }
rm -rf "$out" && mkdir -p "$out"
export STOWSIM_ROOT=$root
q=--quiet
cd "$out"
# A prediction file's inference_ms is a measured time: set to 0 before anything reads it.
untime() { $PY -c "import h5py, sys; h5py.File(sys.argv[1], 'r+').attrs['inference_ms'] = 0.0" "$1"; }
run() {
  echo "+ stowsim $*" >> commands.log
  "$bin" "$@" >> commands.log 2>&1 || { echo "error: stowsim $* failed (see $out/commands.log)" >&2; exit 1; }
}

run generate --config "$root/scenes/default.yaml" --episodes 8 --episodes-per-shard 4 \
  --seed 11 --threads 2 --out data/default $q
run generate --config "$root/scenes/high_clutter.yaml" --episodes 4 --episodes-per-shard 2 \
  --seed 12 --threads 2 --out data/high_clutter $q
"$bin" inspect data/default > inspect_default.txt
run export-episode --data data/high_clutter --episode 1 --out episode_hc1
run train --data data/default --epochs 1 --batch 4 --seed 3 --threads 2 --out runs/vv $q
cut -d, -f1-5 runs/vv/log.csv > vv_losses.csv
run predict --model runs/vv --data data/high_clutter --out pred/vv.h5 --threads 2 $q
untime pred/vv.h5
run evaluate --data data/high_clutter --pred pred/vv.h5 --threads 2 --out report $q
run replay --data data/high_clutter --pred pred/vv.h5 --out replay/vv.csv
run replay --data data/high_clutter --oracle best --out replay/oracle.csv
run distill --teacher runs/vv --data data/default --epochs 1 --batch 4 --seed 3 --threads 2 \
  --out runs/student $q
cut -d, -f1-3 runs/student/log.csv > student_losses.csv
run predict --model runs/student --data data/high_clutter --out pred/student.h5 --threads 2 $q
untime pred/student.h5

PYTHONPATH=$build/python $PY - > python_examples.txt <<'EOF'
import hashlib
import numpy as np
import stowsim
h = lambda b: hashlib.sha256(b).hexdigest()[:16]
ds = stowsim.open_dataset("data/high_clutter")
for e in ds:
    print(e.index, e.seed, e.family, e.content_hash, e.gcu, e.pod, e.strategy, e.production_cost)
    arrays = {n: getattr(e, n) for n in ("rgb", "depth", "mask", "K", "X_BC")}
    arrays.update({"voxels." + n: v for n, v in sorted(e.voxels.items())})
    for name, a in arrays.items():
        a = np.ascontiguousarray(a)
        print(name, a.shape, a.dtype, h(a.tobytes()))
    print(e.affordances.shape, h(e.affordances.tobytes()), sorted(e.walls))
import stowsim.torch as st
vd = st.VoxelDataset("data/default", seed=0, masking="random")
vd.set_epoch(1)
for i in range(len(vd)):
    b = vd[i]
    print(i, {k: h(np.ascontiguousarray(v.numpy()).tobytes()) if hasattr(v, "numpy") else v
             for k, v in sorted(b.items())})
EOF
echo "wrote $out"
