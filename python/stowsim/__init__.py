"""stowsim from Python: datasets, episodes and the static cost, on the same C++ as the CLI.

See docs/python.md. Build with CMake (STOWSIM_BUILD_PYTHON, on when pybind11 is found);
the package is then importable from <build>/python.
"""
from ._core import Dataset, Episode, InputError, cost, open_dataset

__all__ = ["Dataset", "Episode", "InputError", "cost", "open_dataset"]
