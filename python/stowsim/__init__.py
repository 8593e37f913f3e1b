"""stowsim from Python: datasets, episodes, the static cost, physics replay, prediction
files, evaluation and generation, on the same C++ as the CLI (docs/python.md).

Build with CMake (STOWSIM_BUILD_PYTHON, on when pybind11 is found); the package is then
importable from <build>/python, or from where `cmake --install` put it. The PyTorch
datasets are in stowsim.torch (imported on demand: it needs torch).
"""
# An installed package carries the shipped assets, configs and scene families in
# share/ beside the extension, and the C++ finds them there (core/share_dir.h,
# StowsimRoot: $STOWSIM_ROOT, then share/, then the source tree it was built from).
from ._core import (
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
