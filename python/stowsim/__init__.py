"""stowsim from Python: datasets, episodes, the static cost, physics replay, prediction
files, evaluation and generation, on the same C++ as the CLI (docs/python.md).

Build with CMake (STOWSIM_BUILD_PYTHON, on when pybind11 is found); the package is then
importable from <build>/python, or from where `cmake --install` put it. The PyTorch
datasets are in stowsim.torch (imported on demand: it needs torch).
"""
import os as _os

# An installed package carries the shipped assets, configs and scene families in
# share/; from the build tree the C++ finds them in the source tree. STOWSIM_ROOT,
# when set, wins (sim/scene_config.h, StowsimRoot).
_share = _os.path.join(_os.path.dirname(__file__), "share")
if not _os.environ.get("STOWSIM_ROOT") and _os.path.isdir(_os.path.join(_share, "assets")):
    _os.environ["STOWSIM_ROOT"] = _share

from ._core import (  # noqa: E402
    Dataset,
    DatasetSummary,
    Episode,
    InputError,
    Samples,
    cost,
    episode_seed,
    evaluate,
    generate,
    open_dataset,
    read_predictions,
    replay,
    root,
    scene,
    write_predictions,
)


__all__ = [
    "Dataset", "DatasetSummary", "Episode", "InputError", "Samples", "cost", "episode_seed",
    "evaluate", "generate", "open_dataset", "read_predictions", "replay", "root", "scene",
    "write_predictions",
]
