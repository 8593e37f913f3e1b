"""PyTorch datasets over stowsim datasets (docs/python.md), for torch.utils.data.DataLoader.

VoxelDataset gives the C++ trainer's samples (`stowsim train`): its train / validation
split, its seeded epoch order (a shard's episodes kept together, so each shard is read
once per epoch), its masking and its y-flip, from the same C++ (model/plan/epoch_plan.h).
RGBDDataset gives the stored view (RGB, depth, instance mask, camera) with the production
label. Both read each sample on its own (no whole shard), so they work with
DataLoader(num_workers=N); use shuffle=False with VoxelDataset (the order is the trainer's
seeded one; call set_epoch each epoch, as with torch's DistributedSampler).
"""
import os

import numpy as np
import torch
import torch.utils.data

from . import _core

__all__ = ["VoxelDataset", "RGBDDataset"]

_BLADE_ONLY = 4


def _dirs(data):
    return [os.fspath(data)] if isinstance(data, (str, os.PathLike)) else [os.fspath(d) for d in data]


class _ShardReader(torch.utils.data.Dataset):
    """Holds the C++ Samples (the index of the shards' episodes; each sample is read on its
    own). A forked DataLoader worker inherits it; an unpickled one (spawn) reads it anew."""

    def __init__(self, data, images, voxels):
        self.dirs = _dirs(data)
        self._parts = (images, voxels)
        self._samples = None

    @property
    def samples(self):
        if self._samples is None:
            self._samples = _core.Samples(self.dirs, *self._parts)
        return self._samples

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_samples"] = None
        return state


class VoxelDataset(_ShardReader):
    """The trainer's 6 x 32^3 samples of one split of dataset directories (`data`: one or a list).

    split="train": epoch `epoch`'s plan under `seed`, as `stowsim train --seed` draws it: the
    order, a mask pattern per sample (masking="random": one of the 7 non-empty subsets of
    occupy / object / blade, VulcanVoxel's; masking="blade": the blade channel only, the
    flow-matching voxel methods') and a y-flip per sample. split="val": the validation episodes
    in dataset order, blade masked, no flip (the trainer's validation). The split is the
    trainer's: a hash of the episode index against val_fraction (0.1 by default, like train).

    Item k: {"input": [6, 32, 32, 32] (channels occupy, object, blade, then their mask
    indicators), "target": [3, 32, 32, 32], "mask": [3] (1 = masked), "episode": dataset index,
    "pattern": 1..7, "flip": bool}. Voxel order [x][y][z] in the bin frame (docs/dataset.md).
    Every value is 0 or 1: dtype=torch.uint8 (the default) carries them through a DataLoader
    in a quarter of the bytes (as image datasets keep uint8 pixels), and `.float()` gives
    exactly the trainer's float32 tensors; dtype=torch.float32 gives those directly.
    """

    def __init__(self, data, seed=0, epoch=0, split="train", masking="random", val_fraction=0.1,
                 dtype=torch.uint8):
        super().__init__(data, images=False, voxels=True)
        if dtype not in (torch.uint8, torch.float32):
            raise _core.InputError(
                f"stowsim.torch.VoxelDataset: dtype = {dtype}, must be torch.uint8 or torch.float32")
        self.dtype = dtype
        if split not in ("train", "val"):
            raise _core.InputError(f"stowsim.torch.VoxelDataset: split = {split!r}, must be 'train' or 'val'")
        if masking not in ("random", "blade"):
            raise _core.InputError(
                f"stowsim.torch.VoxelDataset: masking = {masking!r}, must be 'random' or 'blade'")
        self.seed, self.split, self.masking = int(seed), split, masking
        self._train, self._val = self.samples.split(float(val_fraction))
        self._episodes = self.samples.episodes
        self.set_epoch(epoch)

    def set_epoch(self, epoch):
        """Plans epoch `epoch` (split="train"): the order, masks and flips of that epoch."""
        self.epoch = int(epoch)
        if self.split == "train":
            self._index, self._pattern, self._flip = self.samples.plan(
                self._train.tolist(), self.seed, self.epoch, self.masking == "random")
        else:
            self._index = self._val
            self._pattern = np.full(len(self._val), _BLADE_ONLY, dtype=np.int32)
            self._flip = np.zeros(len(self._val), dtype=bool)

    def __len__(self):
        return len(self._index)

    def __getitem__(self, k):
        if not -len(self) <= k < len(self):
            raise IndexError(f"sample {k} of {len(self)}")
        i, pattern, flip = int(self._index[k]), int(self._pattern[k]), bool(self._flip[k])
        read = (self.samples.voxel_sample_uint8 if self.dtype == torch.uint8
                else self.samples.voxel_sample)
        x, target, mask = read(i, pattern, flip)
        return {"input": torch.from_numpy(x), "target": torch.from_numpy(target),
                "mask": torch.from_numpy(mask), "episode": int(self._episodes[i]),
                "pattern": pattern, "flip": flip}


class RGBDDataset(_ShardReader):
    """The stored views of dataset directories with the production label.

    Item k: {"rgb": float32 [3, H, W] in [0, 1], "depth": float32 [1, H, W] (m along the
    optical axis, 0 = no return), "mask": int64 [H, W] instance ids, "K": float64 [3, 3],
    "X_BC": float64 [4, 4] (camera in the bin frame), "pose": float64 [7] and "extension":
    the executed critical placement in the bin frame, "strategy": "direct" | "corner" |
    "wall", "episode": dataset index}. No augmentation. split "all", "train" or "val" (the
    trainer's split); with `seed`, the order is the trainer's seeded epoch order (shards kept
    together, set_epoch to change), else dataset order.
    """

    def __init__(self, data, split="all", seed=None, epoch=0, val_fraction=0.1):
        super().__init__(data, images=True, voxels=False)
        if split not in ("all", "train", "val"):
            raise _core.InputError(
                f"stowsim.torch.RGBDDataset: split = {split!r}, must be 'all', 'train' or 'val'")
        train, val = self.samples.split(float(val_fraction))
        self._members = {"all": np.arange(len(self.samples)), "train": train, "val": val}[split]
        self.seed = seed
        self.set_epoch(epoch)

    def set_epoch(self, epoch):
        self.epoch = int(epoch)
        if self.seed is None:
            self._index = self._members
        else:
            self._index, _, _ = self.samples.plan(self._members.tolist(), int(self.seed),
                                                  self.epoch, False)

    def __len__(self):
        return len(self._index)

    def __getitem__(self, k):
        if not -len(self) <= k < len(self):
            raise IndexError(f"sample {k} of {len(self)}")
        d = self.samples.rgbd(int(self._index[k]))
        return {"rgb": torch.from_numpy(d["rgb"]).permute(2, 0, 1).float().div_(255),
                "depth": torch.from_numpy(d["depth"]).unsqueeze(0),
                "mask": torch.from_numpy(d["mask"]).long(), "K": torch.from_numpy(d["K"]),
                "X_BC": torch.from_numpy(d["X_BC"]), "pose": torch.from_numpy(d["pose"]),
                "extension": d["extension"], "strategy": d["strategy"], "episode": d["episode"]}
