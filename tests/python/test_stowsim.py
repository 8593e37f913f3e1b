"""The Python package `stowsim` (python/, docs/python.md) on a small generated dataset.

Run by CTest with Debian's interpreter (/usr/bin/python3: numpy, pytest, h5py and torch
from Debian; a python3 earlier on the PATH may lack them), PYTHONPATH=<build>/python,
STOWSIM_BINARY=<build>/apps/stowsim, STOWSIM_TRAINER_BATCHES (tests/python/trainer_batches.cc),
STOWSIM_BUILD_DIR and CMAKE_COMMAND (the install test).
"""
import json
import os
import re
import shutil
import subprocess
import sys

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
    walls = e.walls
    assert set(walls) >= {"back", "lip"} and len(walls) == 6
    back = walls["back"]
    assert back["vertices"].shape[1] == 3 and back["triangles"].max() < len(back["vertices"])
    # The back wall stands at the pod's depth, within its settled deviation.
    assert np.abs(back["vertices"][:, 0] - e.pod["depth"]).max() <= back["deviation"] + 1e-9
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
    with pytest.raises(stowsim.InputError,
                       match=r": shards = \(none\), must hold at least one complete shard-\*-of-\*\.h5$"):
        stowsim.open_dataset(str(tmp_path))
    e = stowsim.open_dataset(data)[0]
    pose = np.array([0.1, 0, 0.1, 1, 0, 0, 0])
    with pytest.raises(stowsim.InputError,
                       match=r"stowsim.cost: pose\[0\] = nan, must be finite numbers"):
        stowsim.cost(e, np.where(np.arange(7) == 2, np.nan, pose), 0.1)
    with pytest.raises(stowsim.InputError, match="quaternion must have unit norm"):
        stowsim.cost(e, pose * 2, 0.1)
    with pytest.raises(stowsim.InputError,
                       match=r"^stowsim.cost: strategy = sideways, must be one of direct, corner, wall$"):
        stowsim.cost(e, pose, 0.1, strategy="sideways")
    with pytest.raises(stowsim.InputError,
                       match=r"^stowsim.cost: against = both, must be one of reconstructed, true$"):
        stowsim.cost(e, pose, 0.1, against="both")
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


# --- replay ------------------------------------------------------------------------------


def critical(e):
    t = e.trajectory
    return t["pose"][t["critical_step"]], t["extension"][t["critical_step"]]


def test_replaying_the_production_trajectory_gives_the_stored_outcome(data):
    # The replay is deterministic: the stored production replay (made by `generate` on the
    # in-memory scene) is what stowsim.replay(e) finds again on the scene read back. The
    # stored item poses are re-normalised on read, which moves a tilt of 0 to ~1e-8 rad
    # (acos near 1), so numbers agree to 1e-6, everything else exactly.
    for e in stowsim.open_dataset(data):
        again = stowsim.replay(e)
        for key, value in e.replay.items():
            if key == "items":
                for a, b in zip(again[key], value):
                    assert a == pytest.approx(b, abs=1e-6), (e.index, key)
            elif isinstance(value, float):
                assert again[key] == pytest.approx(value, abs=1e-6), (e.index, key)
            else:
                assert again[key] == value, (e.index, key)


def test_replaying_a_pose_equals_the_cli_on_the_same_placement(data, tmp_path):
    ds = stowsim.open_dataset(data)
    # Each episode's critical pose moved 2 cm to the side, written as a prediction file
    # from Python and replayed by `stowsim replay --pred` (its top-1, in the episode's
    # strategy); stowsim.replay on the same placement must give the same verdicts.
    episodes = []
    for e in ds:
        pose, b = critical(e)
        pose = pose.copy()
        pose[1] += 0.02
        episodes.append({"episode": e, "pose": pose[None], "extension": [b]})
    path = str(tmp_path / "shifted.h5")
    stowsim.write_predictions(path, "Shifted", episodes, k=1)
    out = str(tmp_path / "replay.csv")
    r = run("replay", "--data", data, "--pred", path, "--out", out)
    assert r.returncode == 0, r.stderr
    with open(out) as f:
        header, *rows = [line.rstrip("\n").split(",") for line in f]
    col = {name: i for i, name in enumerate(header)}
    assert len(rows) == len(ds)
    for row, e, p in zip(rows, ds, episodes):
        py = stowsim.replay(e, p["pose"][0], p["extension"][0])
        assert int(row[col["episode"]]) == e.index
        assert row[col["verdict"]] == py["verdict"]
        assert float(row[col["achieved_extension"]]) == pytest.approx(py["achieved_extension"], abs=5e-5)
        assert int(row[col["steps"]]) == py["steps"]
    # N poses at once: a list, each equal to its single call.
    e = ds[0]
    poses = np.stack([episodes[0]["pose"][0], critical(e)[0]])
    many = stowsim.replay(e, poses, [0.1, critical(e)[1]], threads=2)
    assert [m["verdict"] for m in many] == [
        stowsim.replay(e, poses[0], 0.1)["verdict"], stowsim.replay(e, poses[1], critical(e)[1])["verdict"]]


def test_a_replay_renders_its_frames(data, tmp_path):
    e = stowsim.open_dataset(data)[0]
    frames = tmp_path / "frames"
    r = stowsim.replay(e, frames_dir=str(frames))
    pngs = sorted(p.name for p in frames.iterdir() if p.suffix == ".png")
    assert pngs and pngs[0] == "frame_00000.png" and (frames / "replay.avi").stat().st_size > 0
    assert r["verdict"] == e.replay["verdict"]


# --- prediction files and evaluation -----------------------------------------------------


@pytest.fixture(scope="session")
def predicted(data, tmp_path_factory):
    """`stowsim predict` of a one-epoch VulcanVoxel on the test data."""
    d = tmp_path_factory.mktemp("pred")
    r = run("train", "--data", data, "--epochs", "1", "--batch", "2", "--threads", "2",
            "--quiet", "--out", str(d / "run"))
    assert r.returncode == 0, r.stderr
    path = str(d / "vv.h5")
    r = run("predict", "--model", str(d / "run"), "--data", data, "--out", path,
            "--candidates", "20", "--threads", "2", "--quiet")
    assert r.returncode == 0, r.stderr
    return path


def test_a_loaded_model_predicts_what_stowsim_predict_wrote(data, predicted):
    """stowsim.models in one process with torch imported first, as a user has it: the
    model's placements and Ô_blade equal the CLI's file, episode by episode."""
    import torch
    import stowsim.models

    torch.set_num_threads(2)  # the same libtorch as stowsim._models: the CLI ran with 2
    run_dir = os.path.join(os.path.dirname(predicted), "run")
    model = stowsim.models.load_model(run_dir)
    assert model.method == "VulcanVoxel" and model.cli == "vulcanvoxel"
    assert len(model.trained_on["data_versions"]) == 1
    assert model.trained_on["weights_only"] is False
    written = {p["episode"]: p for p in stowsim.read_predictions(predicted)["episodes"]}
    ds = stowsim.open_dataset(data)
    for e in ds:
        p = model.predict(e, k=5, candidates=20)
        f = written[e.index]
        assert p["episode"] == e.index
        # The file's poses went through its 7-number round trip (the quaternion is
        # normalised on read): equal to the last bits, not bit for bit.
        np.testing.assert_allclose(p["top_k"]["pose"], f["pose"], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(p["top_k"]["extension"], f["extension"])
        np.testing.assert_array_equal(p["top_k"]["score"], f["score"])
        np.testing.assert_allclose(p["candidates"]["pose"], f["candidate_pose"], rtol=0,
                                   atol=1e-12)
        assert p["blade_probability"].shape == (32, 32, 32)
        assert p["blade_probability"].dtype == np.float32
        np.testing.assert_array_equal(p["blade_occupancy"].reshape(-1),
                                      np.asarray(f["blade_occupancy"]).reshape(-1))
        np.testing.assert_array_equal(p["blade_occupancy"], p["blade_probability"] >= 0.5)

    with pytest.raises(stowsim.InputError, match="model = \\(missing\\)"):
        stowsim.models.load_model("no-such-model")


def test_predictions_round_trip(predicted, tmp_path):
    f = stowsim.read_predictions(predicted)
    assert f["method"] == "VulcanVoxel" and f["k"] == 5 and f["inference_ms"] > 0
    ep = f["episodes"][0]
    assert ep["pose"].shape == (5, 7) and ep["candidate_pose"].shape[1] == 7
    assert ep["blade_occupancy"] is None or ep["blade_occupancy"].shape == (32, 32, 32)
    copy = str(tmp_path / "copy.h5")
    stowsim.write_predictions(copy, f["method"], f["episodes"], k=f["k"], candidates=f["candidates"],
                              dataset=f["dataset"], inputs=f["inputs"],
                              inference_ms=f["inference_ms"], teacher=f["teacher"])
    g = stowsim.read_predictions(copy)
    for key in ("method", "k", "candidates", "dataset", "inputs", "inference_ms", "teacher"):
        assert g[key] == f[key], key
    for a, b in zip(f["episodes"], g["episodes"]):
        assert a.keys() == b.keys()
        for key in a:
            if key in ("pose", "candidate_pose"):
                # Poses are held as rotation matrices in C++: quaternion -> matrix ->
                # quaternion rounds in the last bits.
                assert np.allclose(a[key], b[key], rtol=0, atol=1e-12), key
            elif isinstance(a[key], np.ndarray):
                assert np.array_equal(a[key], b[key]), key
            else:
                assert a[key] == b[key], key


def metrics_without_sources(metrics):
    """metrics.json with the file names of the rows left out (they differ by design)."""
    text = json.dumps(metrics, sort_keys=True)
    return re.sub(r'"source": "[^"]*"', '"source": ""', text)


def test_predictions_written_from_python_evaluate_like_stowsim_predict(data, predicted, tmp_path):
    f = stowsim.read_predictions(predicted)
    copy = str(tmp_path / "from_python.h5")
    # Rebuilt from numpy arrays as a user's model would give them (floats, lists).
    episodes = [{"episode": e["episode"], "content_hash": e["content_hash"],
                 "pose": e["pose"].tolist(), "extension": list(e["extension"]), "score": e["score"],
                 "candidate_pose": e["candidate_pose"], "candidate_extension": e["candidate_extension"],
                 "candidate_score": e["candidate_score"], "blade_occupancy": e["blade_occupancy"]}
                for e in f["episodes"]]
    stowsim.write_predictions(copy, f["method"], episodes, k=f["k"], candidates=f["candidates"],
                              inputs=f["inputs"], inference_ms=f["inference_ms"])
    a = stowsim.evaluate([data], [predicted], str(tmp_path / "a"), replay=True, threads=2)
    b = stowsim.evaluate([data], [copy], str(tmp_path / "b"), replay=True, threads=2)
    assert metrics_without_sources(a["metrics"]) == metrics_without_sources(b["metrics"])
    assert os.path.exists(a["index_html"]) and os.path.exists(a["tables_md"])
    # The CLI on the same file writes the same metrics.
    r = run("evaluate", "--data", data, "--pred", copy, "--out", str(tmp_path / "cli"),
            "--threads", "2", "--quiet")
    assert r.returncode == 0, r.stderr
    with open(tmp_path / "cli" / "metrics.json") as fh:
        cli = json.load(fh)
    assert metrics_without_sources(cli) == metrics_without_sources(b["metrics"])
    assert "VulcanVoxel" in json.dumps(b["metrics"]) and "Oracle" in json.dumps(b["metrics"])


def test_python_evaluate_labels_rows_and_seeds_its_intervals(data, predicted, tmp_path):
    def run_eval(name, preds, **kw):
        return stowsim.evaluate([data], preds, str(tmp_path / name), replay=False, threads=2, **kw)

    # Two labels of one file: two rows (the CLI's --pred LABEL=FILE), with equal results.
    a = run_eval("a", ["first=" + predicted, "second=" + predicted], bootstrap=200,
                 bootstrap_seed=3)
    assert [m["name"] for m in a["metrics"]["methods"]][-2:] == ["first", "second"]
    results = a["metrics"]["splits"][0]["results"]["reconstructed"]
    assert results["first"] == results["second"]
    assert a["metrics"]["bootstrap"]["resamples"] == 200 and a["metrics"]["bootstrap"]["seed"] == 3
    assert results["first"]["All"]["ci95"]["viol"] is not None
    # The same seed gives the same intervals; no resamples, none.
    again = run_eval("again", ["first=" + predicted, "second=" + predicted], bootstrap=200,
                     bootstrap_seed=3)
    assert metrics_without_sources(again["metrics"]) == metrics_without_sources(a["metrics"])
    none = run_eval("none", [predicted], bootstrap=0)
    row = none["metrics"]["methods"][-1]["name"]
    assert none["metrics"]["splits"][0]["results"]["reconstructed"][row]["All"]["ci95"] is None
    with pytest.raises(stowsim.InputError, match="--bootstrap"):
        run_eval("bad", [predicted], bootstrap=-1)


def test_bad_predictions_raise_input_error(data, tmp_path):
    e = stowsim.open_dataset(data)[0]
    pose, b = critical(e)
    bad = pose.copy()
    bad[0] = np.nan
    path = str(tmp_path / "bad.h5")
    with pytest.raises(stowsim.InputError,
                       match=r"stowsim.write_predictions episodes\[0\]: pose\[0\] = nan, must be finite"):
        stowsim.write_predictions(path, "M", [{"episode": e, "pose": [bad], "extension": [b]}])
    with pytest.raises(stowsim.InputError, match=r"episodes\[0\] = int, must be a dict"):
        stowsim.write_predictions(path, "M", [3])
    with pytest.raises(stowsim.InputError, match=r"more than k|top_k|k = "):
        stowsim.write_predictions(path, "M", [{"episode": 0, "pose": [pose] * 6, "extension": [b] * 6}], k=5)
    assert not os.path.exists(path)  # nothing written, not even a partial file
    with pytest.raises(stowsim.InputError,
                       match=r"bad.h5: file = not an HDF5 file, must be a complete stowsim prediction file"):
        open(path, "w").write("not a prediction file")
        stowsim.read_predictions(path)
    with pytest.raises(stowsim.InputError, match="applies to a pose"):
        stowsim.replay(e, strategy="wall")


# --- generate and scene ------------------------------------------------------------------


def test_generate_and_scene_build_the_same_episodes(tmp_path):
    out = str(tmp_path / "gen")
    config = f"{ROOT}/scenes/sparse.yaml"
    summary = stowsim.generate(config, 2, out, seed=11, threads=2, replay=False)
    assert summary["episodes"] == 2 and summary["generated"] == 2
    ds = stowsim.open_dataset(out)
    e = stowsim.scene(config, stowsim.episode_seed(11, 1), index=1, replay=False)
    assert e.content_hash == ds[1].content_hash  # bit for bit the same episode
    assert np.array_equal(e.depth, ds[1].depth) and e.replay is None
    # An in-memory episode scores like a stored one.
    pose, b = critical(e)
    assert stowsim.cost(e, pose, b)["total"] == stowsim.cost(ds[1], pose, b)["total"]
    with pytest.raises(stowsim.InputError, match=r"nope.yaml"):
        stowsim.scene(str(tmp_path / "nope.yaml"), 1)
    with pytest.raises(stowsim.InputError, match=r"episodes"):
        stowsim.generate(config, 0, str(tmp_path / "none"))


# --- stowsim.torch -----------------------------------------------------------------------


def trainer_rows(data, method, seed, epoch, rows, tmp_path):
    out = str(tmp_path / f"{method}.bin")
    r = subprocess.run([os.environ["STOWSIM_TRAINER_BATCHES"], data, method, str(seed), str(epoch),
                        str(rows), out], capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    raw = np.fromfile(out, dtype=np.uint8)
    row = 8 + 4 * (6 * 32**3 + 3 * 32**3 + 3)
    assert raw.size % row == 0
    result = []
    for k in range(raw.size // row):
        chunk = raw[k * row:(k + 1) * row]
        episode = int(chunk[:8].view(np.uint64)[0])
        floats = chunk[8:].view(np.float32)
        result.append((episode, floats[:6 * 32**3].reshape(6, 32, 32, 32),
                       floats[6 * 32**3:9 * 32**3].reshape(3, 32, 32, 32), floats[9 * 32**3:]))
    return result


@pytest.mark.parametrize("method,masking", [("vulcanvoxel", "random"), ("voxel-fm-pose", "blade")])
def test_voxel_dataset_gives_the_cpp_trainers_samples(data, tmp_path, method, masking):
    torch = pytest.importorskip("torch")
    import stowsim.torch as st
    for epoch in (1, 2):
        expected = trainer_rows(data, method, 7, epoch, 3, tmp_path)
        ds = st.VoxelDataset(data, seed=7, epoch=epoch, masking=masking, dtype=torch.float32)
        small = st.VoxelDataset(data, seed=7, epoch=epoch, masking=masking)  # uint8
        assert len(ds) == len(small) == len(expected)
        for k, (episode, x, target, mask) in enumerate(expected):
            s, u = ds[k], small[k]
            assert s["episode"] == u["episode"] == episode
            assert s["input"].dtype == torch.float32 and s["input"].shape == (6, 32, 32, 32)
            assert u["input"].dtype == torch.uint8
            for key, want in (("input", x), ("target", target), ("mask", mask)):
                assert np.array_equal(s[key].numpy(), want), key
                assert np.array_equal(u[key].float().numpy(), want), key
    # The sample is the episode's voxels, masked and flipped as stated.
    e = {e.index: e for e in stowsim.open_dataset(data)}
    for k in range(len(ds)):
        s = ds[k]
        blade = e[s["episode"]].voxels["blade"].astype(np.float32)
        if s["flip"]:
            blade = blade[:, ::-1, :]
        assert np.array_equal(s["target"][2].numpy(), blade)
        assert bool(s["mask"][2]) == bool(s["pattern"] & 4)


def test_voxel_dataset_works_with_a_dataloader_of_two_workers(data):
    torch = pytest.importorskip("torch")
    import stowsim.torch as st
    ds = st.VoxelDataset(data, seed=3, epoch=1)
    loader = torch.utils.data.DataLoader(ds, batch_size=2, num_workers=2)
    batches = list(loader)
    direct = torch.stack([ds[k]["input"] for k in range(len(ds))])
    assert torch.equal(torch.cat([b["input"] for b in batches]), direct)
    val = st.VoxelDataset(data, split="val", val_fraction=0.5)
    assert len(val) + len(st.VoxelDataset(data, val_fraction=0.5)) == 3
    with pytest.raises(stowsim.InputError, match="split = 'test'"):
        st.VoxelDataset(data, split="test")


def test_rgbd_dataset_gives_the_stored_view_and_label(data):
    torch = pytest.importorskip("torch")
    import stowsim.torch as st
    ds = st.RGBDDataset(data)
    eps = stowsim.open_dataset(data)
    assert len(ds) == len(eps)
    for k in range(len(ds)):
        s, e = ds[k], eps[k]
        assert s["episode"] == e.index
        assert torch.equal(s["rgb"], torch.from_numpy(e.rgb.copy()).permute(2, 0, 1).float() / 255)
        assert np.array_equal(s["depth"][0].numpy(), e.depth)
        assert np.array_equal(s["mask"].numpy(), e.mask)
        assert np.allclose(s["pose"].numpy(), critical(e)[0]) and s["extension"] == critical(e)[1]
        assert np.array_equal(s["K"].numpy(), e.K) and s["strategy"] == e.strategy
    # Batches of one: a container's /dev/shm may be small (Docker's default is 64 MB).
    loader = torch.utils.data.DataLoader(st.RGBDDataset(data, seed=1), batch_size=1, num_workers=2)
    batches = list(loader)
    assert sorted(int(b["episode"]) for b in batches) == [0, 1, 2]
    assert batches[0]["rgb"].shape[:2] == (1, 3)


# --- install -----------------------------------------------------------------------------


def test_the_installed_package_runs_without_the_source_tree(tmp_path):
    prefix = tmp_path / "prefix"
    r = subprocess.run([os.environ["CMAKE_COMMAND"], "--install", os.environ["STOWSIM_BUILD_DIR"],
                        "--prefix", str(prefix)], capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    site = prefix / "lib" / "python3" / "dist-packages"
    env = {k: v for k, v in os.environ.items() if k not in ("STOWSIM_ROOT", "PYTHONPATH")}
    env["PYTHONPATH"] = str(site)
    script = (
        "import os, stowsim\n"
        "print(stowsim.__file__)\n"
        "print(stowsim.root())\n"
        "e = stowsim.scene(os.path.join(stowsim.root(), 'scenes', 'sparse.yaml'), 4, perceive=False, replay=False)\n"
        "t = e.trajectory\n"
        "print(stowsim.cost(e, t['pose'][t['critical_step']], t['extension'][t['critical_step']])['total'])\n")
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=tmp_path,
                       env=env, check=False)
    assert r.returncode == 0, r.stderr
    file, root, total = r.stdout.split("\n")[:3]
    assert file.startswith(str(site)) and root.startswith(str(site))
    assert float(total) >= 0


# --- the documentation ---------------------------------------------------------------------


@pytest.mark.parametrize("block", [0, 1])
def test_the_examples_of_docs_python_md_run(data, tmp_path, block):
    pytest.importorskip("torch")
    with open(os.path.join(ROOT, "docs", "python.md")) as f:
        blocks = re.findall(r"```python\n(.*?)```", f.read(), re.S)
    code = blocks[block]
    # The dataset and output lines name the user's paths; this test's go in their place.
    code, n = re.subn(r'^DATA, OUT = .*$', f"DATA, OUT = {data!r}, {str(tmp_path)!r}", code, flags=re.M)
    code, m = re.subn(r'^DATA = .*$', f"DATA = {data!r}", code, flags=re.M)
    assert n + m == 1, "the example must set DATA (and OUT) on one line"
    env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(os.path.abspath(stowsim.__file__))))
    subprocess.run([sys.executable, "-c", code], check=True, cwd=tmp_path, env=env, timeout=600)
