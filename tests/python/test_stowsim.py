"""The Python package `stowsim` (python/, docs/python.md) on a small generated dataset.

Run by CTest with Debian's interpreter (/usr/bin/python3: numpy and pytest from Debian;
a python3 earlier on the PATH may lack them), PYTHONPATH=<build>/python and
STOWSIM_BINARY=<build>/apps/stowsim.
"""
import os
import re
import shutil
import subprocess

import numpy as np
import pytest

import stowsim

STOWSIM = os.environ["STOWSIM_BINARY"]
ROOT = os.environ["STOWSIM_SOURCE_ROOT"]


def run(*args):
    return subprocess.run([STOWSIM, *args], capture_output=True, text=True, check=False)


@pytest.fixture(scope="session")
def data(tmp_path_factory):
    d = str(tmp_path_factory.mktemp("py") / "data")
    r = run("generate", "--config", f"{ROOT}/scenes/sparse.yaml", "--episodes", "3",
            "--seed", "3", "--quiet", "--out", d)
    assert r.returncode == 0, r.stderr
    r = run("voxelize", "--data", d)
    assert r.returncode == 0, r.stderr
    return d


def test_a_dataset_is_a_sequence_of_its_episodes(data):
    ds = stowsim.open_dataset(data)
    assert len(ds) == 3
    assert [e.index for e in ds] == [0, 1, 2]  # iteration through __getitem__ until IndexError
    assert ds[-1].index == 2
    with pytest.raises(IndexError):
        ds[3]


def test_an_episode_exposes_its_arrays(data):
    e = stowsim.open_dataset(data)[1]
    h, w = e.depth.shape
    assert e.rgb.shape == (h, w, 3) and e.rgb.dtype == np.uint8
    assert e.depth.dtype == np.float32 and e.mask.dtype == np.uint8 and e.mask.shape == (h, w)
    assert not e.depth.flags.writeable  # a view of the C++ buffer, not a copy
    assert e.K.shape == (3, 3) and e.K[2, 2] == 1 and e.K[0, 2] == pytest.approx(w / 2, rel=0.2)
    assert e.X_BC.shape == (4, 4)
    rot = e.X_BC[:3, :3]
    assert np.allclose(rot @ rot.T, np.eye(3), atol=1e-9)
    assert e.strategy in ("direct", "corner", "wall")
    assert len(e.items) >= 1 and len(e.items[0]["pose"]) == 7
    t = e.trajectory
    assert t["pose"].shape[1] == 7 and len(t["extension"]) == len(t["primitive"])
    a = e.affordances
    assert set(a.dtype.names) >= {"strategy", "y", "z", "roll", "extension", "cost", "mode"}
    v = e.voxels
    assert v["occupy"].shape == (32, 32, 32) and v["blade"].sum() > 0
    assert e.replay is not None and isinstance(e.replay["success"], bool)


def test_rgb_is_rgb_and_matches_the_stored_image(data):
    # h5py reads the same shard: the stored image is RGB (docs/dataset.md), the
    # C++ side holds BGR and the package shows it back as RGB.
    h5py = pytest.importorskip("h5py")
    shard = sorted(f for f in os.listdir(data) if f.startswith("shard-"))[0]
    with h5py.File(os.path.join(data, shard), "r") as f:
        name = sorted(f["episodes"].keys())[0]
        stored = f["episodes"][name]["rgb"][()]
    e = stowsim.open_dataset(data)[0]
    assert np.array_equal(e.rgb, stored)


def test_cost_equals_the_cli_to_the_printed_digits(data):
    e = stowsim.open_dataset(data)[2]
    t = e.trajectory
    pose, b = t["pose"][t["critical_step"]], t["extension"][t["critical_step"]]
    for against in ("true", "reconstructed"):
        py = stowsim.cost(e, pose, b, against=against, strategy="direct")
        r = run("cost", "--data", data, "--episode", "2", "--pose", " ".join(repr(x) for x in pose),
                "--extension", repr(b), "--strategy", "direct", "--against", against)
        assert r.returncode == 0, r.stderr
        total = re.search(r"total\s+([-0-9.]+)", r.stdout)
        assert total, r.stdout
        assert f"{py['total']:.3f}" == total.group(1)
        for name, cost in zip(py["element_names"], py["element_cost"]):
            line = re.search(rf"^\s+{re.escape(name)}\s+\S+(?: \S+)?\s+[-0-9.]+\s+([-0-9.]+)",
                             r.stdout, re.M)
            assert line and f"{cost:.3f}" == line.group(1), (name, r.stdout)


def test_cost_is_vectorised_over_placements(data):
    e = stowsim.open_dataset(data)[0]
    rng = np.random.default_rng(0)
    poses = np.tile(e.trajectory["pose"][e.trajectory["critical_step"]], (16, 1))
    poses[:, 1] += rng.uniform(-0.05, 0.05, 16)
    ext = rng.uniform(0.05, 0.25, 16)
    batch = stowsim.cost(e, poses, ext, threads=2)
    assert batch["total"].shape == (16,) and batch["element_cost"].shape[0] == 16
    for i in (0, 7, 15):
        one = stowsim.cost(e, poses[i], ext[i])
        assert one["total"] == batch["total"][i]
    assert batch["strategy"] == e.strategy  # strategy=None: the episode's executed one


def test_bad_input_raises_input_error_with_the_one_line_message(data, tmp_path):
    assert issubclass(stowsim.InputError, ValueError)
    with pytest.raises(stowsim.InputError, match="no complete shard"):
        stowsim.open_dataset(str(tmp_path))
    e = stowsim.open_dataset(data)[0]
    pose = np.array([0.1, 0, 0.1, 1, 0, 0, 0])
    with pytest.raises(stowsim.InputError,
                       match=r"stowsim.cost: pose\[0\] = nan, must be finite numbers"):
        stowsim.cost(e, np.where(np.arange(7) == 2, np.nan, pose), 0.1)
    with pytest.raises(stowsim.InputError, match="quaternion must have unit norm"):
        stowsim.cost(e, pose * 2, 0.1)
    with pytest.raises(stowsim.InputError, match="must be direct, corner or wall"):
        stowsim.cost(e, pose, 0.1, strategy="sideways")
    # A tampered shard: one byte of an episode's depth changed behind the reader's back.
    h5py = pytest.importorskip("h5py")
    bad = str(tmp_path / "bad")
    shutil.copytree(data, bad)
    shard = sorted(f for f in os.listdir(bad) if f.startswith("shard-"))[0]
    with h5py.File(os.path.join(bad, shard), "r+") as f:
        name = sorted(f["episodes"].keys())[0]
        depth = f["episodes"][name]["depth"]
        d = depth[()]
        d[10, 10] += 0.5
        depth[...] = d
    with pytest.raises(stowsim.InputError, match="content_hash = .*does not match the episode.s content"):
        stowsim.open_dataset(bad)[0]
