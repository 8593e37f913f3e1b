#!/usr/bin/python3
"""Speed of the Python package (docs/python.md), one JSON object per result (DESIGN.md §8).

1. stowsim.cost on a batch of 1,000 placements of one episode (threads=1, the episode's cost
   field already built and cached), against the C++ bench's per-placement time measured in
   the same run (bench/validator_bench, BM_EvaluateCost: the same default scene, seed 7, and
   the same placement distribution). Reported as us per placement and their ratio.
2. stowsim.torch.VoxelDataset through DataLoader(num_workers=2, batch_size=32): samples/s
   over whole epochs of a local dataset, for dtype uint8 (the default) and float32.

Run with Debian's interpreter (numpy, torch): /usr/bin/python3 bench/python_bench.py
    --build build [--data DIR] [--episodes 96] [--repeat 6] [--repetitions 5]
Without --data it generates --episodes sparse episodes (no replay) into a temporary directory.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time


def emit(name, value, unit, **conditions):
    print(json.dumps({"name": name, "value": round(value, 4), "unit": unit,
                      "conditions": conditions}), flush=True)


def cpp_cost_times(build):
    """validator_bench's EvaluateCost minimum time per placement (us), by strategy."""
    r = subprocess.run([os.path.join(build, "bench", "validator_bench"),
                        "--benchmark_filter=evaluate_cost"], capture_output=True, text=True,
                       check=True)
    out = {}
    for line in r.stdout.splitlines():
        row = json.loads(line)
        name = row["name"]
        if name.startswith("evaluate_cost_") and name.endswith("_time_min"):
            out[name[len("evaluate_cost_"):-len("_time_min")].lower()] = row["value"]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default="build", help="CMake build directory")
    ap.add_argument("--data", help="dataset for the VoxelDataset part (voxelized)")
    ap.add_argument("--episodes", type=int, default=96, help="episodes to generate without --data")
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--placements", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=6, help="times the dataset is listed per epoch")
    args = ap.parse_args()
    sys.path.insert(0, os.path.join(args.build, "python"))
    import numpy as np
    import stowsim

    root = stowsim.root()
    # 1. cost
    e = stowsim.scene(os.path.join(root, "scenes", "default.yaml"), 7, perceive=False, replay=False)
    pod = e.pod
    rng = np.random.default_rng(13)
    n = args.placements
    roll = rng.uniform(-math.pi / 2, math.pi / 2, n)
    poses = np.zeros((n, 7))
    poses[:, 0] = rng.uniform(-0.02, 0.02, n)
    poses[:, 1] = rng.uniform(-pod["width"] / 2 + 0.01, pod["width"] / 2 - 0.01, n)
    poses[:, 2] = rng.uniform(0.03, pod["height"] - 0.03, n)
    poses[:, 3] = np.cos(roll / 2)
    poses[:, 4] = np.sin(roll / 2)
    ext = rng.uniform(0.05, min(0.30, pod["depth"]), n)
    cpp = cpp_cost_times(args.build)
    stowsim.cost(e, poses[:1], ext[:1])  # builds and caches the field
    for strategy in ("direct", "corner", "wall"):
        times = []
        for _ in range(args.repetitions):
            t0 = time.perf_counter()
            stowsim.cost(e, poses, ext, strategy=strategy, threads=1)
            times.append(time.perf_counter() - t0)
        us = 1e6 * min(times) / n
        common = dict(placements=n, threads=1, repetitions=args.repetitions, scene_seed=7,
                      family="default", statistic="min")
        emit(f"python_cost_{strategy}_time_min", us, "us per placement", **common)
        if strategy in cpp:
            emit(f"python_cost_{strategy}_vs_cpp", us / cpp[strategy], "ratio",
                 cpp_us_per_placement=cpp[strategy], **common)

    # 2. VoxelDataset + DataLoader
    import torch
    import stowsim.torch as st

    with tempfile.TemporaryDirectory() as tmp:
        data = args.data
        if data is None:
            data = os.path.join(tmp, "data")
            stowsim.generate(os.path.join(root, "scenes", "sparse.yaml"), args.episodes, data,
                             seed=1, threads=2, replay=False)
        # The directory listed `--repeat` times: a longer epoch from a small local dataset
        # (each copy's shards are their own blocks), so worker start-up does not dominate.
        for dtype in (torch.uint8, torch.float32):
            ds = st.VoxelDataset([data] * args.repeat, seed=0, epoch=1, dtype=dtype)
            rates = []
            for epoch in range(1, args.repetitions + 1):
                ds.set_epoch(epoch)
                loader = torch.utils.data.DataLoader(ds, batch_size=32, num_workers=2)
                t0 = time.perf_counter()
                count = 0
                for batch in loader:
                    count += batch["input"].shape[0]
                rates.append(count / (time.perf_counter() - t0))
            name = str(dtype).replace("torch.", "")
            common = dict(samples=len(ds), batch=32, num_workers=2, dtype=name,
                          repetitions=args.repetitions, hardware_threads=os.cpu_count(),
                          episodes=len(ds) // args.repeat, repeat=args.repeat)
            emit(f"python_voxel_dataset_{name}_rate_best", max(rates), "samples/s", **common)
            emit(f"python_voxel_dataset_{name}_rate_median", sorted(rates)[len(rates) // 2],
                 "samples/s", **common)


if __name__ == "__main__":
    main()
