"""Trained models from Python (docs/python.md, "Models"): the CLI's own prediction code in
the extension stowsim._models, which links libtorch (importing stowsim alone does not).

    import stowsim, stowsim.models
    model = stowsim.models.load_model("runs/vv")          # or an exported model, or a name
    p = model.predict(stowsim.open_dataset("data/test")[0], k=5, candidates=100)
    p["top_k"]["pose"], p["blade_probability"]             # k x 7; 32^3 float32 (voxel methods)
"""
import os

from . import _core
from ._models import Model


def load_model(name_or_path, device="cpu"):
    """A Model from a run or exported model directory, a checkpoint file, or the name of a
    model shipped in the data directory's models/ (stowsim.root()/models/<name>)."""
    if os.path.exists(name_or_path):
        return Model(name_or_path, device)
    shipped = os.path.join(_core.root(), "models")
    path = os.path.join(shipped, name_or_path)
    if os.path.isdir(path):
        return Model(path, device)
    names = sorted(os.listdir(shipped)) if os.path.isdir(shipped) else []
    raise _core.InputError(
        f"{name_or_path}: model = (missing), must be a model directory, a checkpoint file or "
        f"a shipped model's name ({', '.join(names) if names else 'none shipped in ' + shipped})")


__all__ = ["Model", "load_model"]
