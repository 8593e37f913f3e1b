#!/usr/bin/env bash
# The pip path of docs/python.md ("Installing with pip"), end to end: builds the wheel
# offline with Debian's pip, setuptools and wheel (pip wheel --no-build-isolation), installs
# it into a fresh venv (--system-site-packages, for Debian's numpy), and from another
# directory, with STOWSIM_ROOT and PYTHONPATH unset, checks that the installed package
# finds its own data (stowsim.root() is the venv's stowsim/share, not the source tree),
# that the `stowsim` console command runs the CLI (generate 2 episodes, train 1 epoch), that
# the extension opens that dataset, scores a pose and replays it, and that stowsim.models
# runs the trained model.
# Slow (the wheel is a Release build: minutes; incremental in build-wheel/ afterwards):
# CTest `python_wheel_slow_test` (label slow), not in the default CI.
# Usage: scripts/wheel_check.sh   (STOWSIM_WHEEL_BUILD, STOWSIM_WHEEL_JOBS: setup.py)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d /tmp/stowsim-wheel.XXXXXX)
trap 'rm -rf "$tmp"' EXIT

/usr/bin/python3 -m venv --system-site-packages "$tmp/build-venv"
echo "wheel_check: pip wheel --no-build-isolation $root"
"$tmp/build-venv/bin/pip" wheel --no-build-isolation --no-deps --no-index -q -w "$tmp/wheels" \
  "$root"
wheel=$(ls "$tmp"/wheels/stowsim-*.whl)
echo "wheel_check: built $(basename "$wheel") ($(du -h "$wheel" | cut -f1))"

/usr/bin/python3 -m venv --system-site-packages "$tmp/venv"
"$tmp/venv/bin/pip" install --no-deps --no-index -q "$wheel"
mkdir "$tmp/work"
cd "$tmp/work"
env -u STOWSIM_ROOT -u PYTHONPATH VENV="$tmp/venv" "$tmp/venv/bin/python" - <<'PY'
import math
import os
import subprocess

import stowsim

venv = os.environ["VENV"]
package = os.path.dirname(os.path.realpath(stowsim.__file__))
assert package.startswith(os.path.realpath(venv)), f"stowsim imported from {package}"
share = os.path.realpath(stowsim.root())
assert share == os.path.join(package, "share"), f"stowsim.root() is {share}"
print(f"wheel_check: stowsim {package}, data {share}")

cli = os.path.join(venv, "bin", "stowsim")
version = subprocess.run([cli, "--version"], check=True, capture_output=True, text=True)
print(f"wheel_check: {cli} --version: {version.stdout.strip()}")
family = os.path.join(share, "scenes", "sparse.yaml")
subprocess.run([cli, "generate", "--config", family, "--episodes", "2", "--seed", "3",
                "--out", "data", "--threads", "2", "--quiet"], check=True)

ds = stowsim.open_dataset("data")
assert len(ds) == 2, len(ds)
e = ds[1]
t = e.trajectory
pose, b = t["pose"][t["critical_step"]], t["extension"][t["critical_step"]]
c = stowsim.cost(e, pose, b)
assert math.isfinite(c["total"]) and c["total"] >= 0, c["total"]
r = stowsim.replay(e)
assert r["verdict"] == e.replay["verdict"], (r["verdict"], e.replay["verdict"])
print(f"wheel_check: 2 episodes; episode 1 {e.strategy}, C_total {c['total']:.2f} cm, "
      f"replay {r['verdict']} (as stored)")

# A 1-epoch VulcanVoxel trained with the console command, run from Python (stowsim._models).
subprocess.run([cli, "train", "--data", "data", "--out", "run", "--epochs", "1", "--batch", "2",
                "--val-fraction", "0", "--threads", "2", "--quiet"], check=True)
import stowsim.models  # noqa: E402

p = stowsim.models.load_model("run").predict(e, k=3, candidates=10)
assert p["top_k"]["pose"].shape[1] == 7 and p["blade_probability"].shape == (32, 32, 32)
print(f"wheel_check: stowsim.models: {p['method']}, {len(p['top_k']['pose'])} placements")
PY
echo "wheel_check: PASS"
