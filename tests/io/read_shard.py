#!/usr/bin/env python3
"""Reads a stowsim shard with h5py alone and prints what dataset_test.cc checks, as JSON.

Usage: read_shard.py SHARD.h5

Prints one JSON object: the root attributes the test needs, and per episode its
index, seed, content hash, image shapes, RGB channel sums (to check the channel
order), strategy, item count, the critical blade pose, the first affordance row
and the number of affordances with cost < 1. Only h5py and numpy are used, so
this doubles as a check that docs/dataset.md's layout is readable without stowsim.
"""
import json
import sys

import h5py
import numpy as np


def main(path):
    with h5py.File(path, "r") as f:
        out = {
            "format": f.attrs["format"],
            "stowsim_schema_version": int(f.attrs["stowsim_schema_version"]),
            "data_version": int(f.attrs.get("data_version", 1)),
            "episode_count": int(f.attrs["episode_count"]),
            "episodes": [],
        }
        for name in sorted(f["episodes"]):
            g = f["episodes"][name]
            rgb = g["rgb"][()]
            affordances = g["affordances"][()]
            critical = int(g["critical_step"][()])
            first = None
            if len(affordances):
                first = {field: affordances[field][0].item() for field in affordances.dtype.names}
            out["episodes"].append({
                "name": name,
                "index": int(g["index"][()]),
                "seed": int(g["seed"][()]),
                "content_hash": g.attrs["content_hash"],
                "rgb_shape": list(rgb.shape),
                "depth_shape": list(g["depth"].shape),
                "mask_shape": list(g["mask"].shape),
                "rgb_channel_sums": [int(s) for s in rgb.reshape(-1, 3).sum(axis=0, dtype=np.int64)],
                "strategy": int(g["strategy"][()]),
                "strategy_name": g["strategy"].attrs["name"],
                "items": int(g["items/pose"].shape[0]),
                "critical_pose": [float(v) for v in g["trajectory/pose"][critical]],
                "first_affordance": first,
                "valid_affordances": int(np.count_nonzero(affordances["cost"] < 1.0)),
            })
    json.dump(out, sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
