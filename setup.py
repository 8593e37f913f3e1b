"""Builds the stowsim Python package with the project's CMake, for `pip install .` and
`pip wheel .` (docs/python.md, "Installing with pip"; pyproject.toml has the metadata).

The package holds the pybind11 extensions stowsim._core and stowsim._models (the
libtorch-bound one, stowsim.models), the Python modules of python/stowsim,
the `stowsim` CLI as stowsim/bin/stowsim (run by the `stowsim` console command,
stowsim/cli.py) and the shipped data as stowsim/share (assets/, config/, scenes/), where the
C++ finds it (core/share_dir.h). Both binaries link stowsim's own code statically and
Debian 12's libraries (Bullet, OSMesa, assimp, OpenCV, HDF5, yaml-cpp, urdfdom and, for the
CLI, libtorch) dynamically: the wheel is for Debian 12 on x86-64 with those packages
installed (scripts/setup.sh), not a manylinux wheel.

Environment: STOWSIM_WHEEL_BUILD (the CMake build directory; default build-wheel in the
source tree, kept between runs so a rebuild is incremental), STOWSIM_WHEEL_JOBS (parallel
jobs; default: the CPU count).
"""
import os
import pathlib
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


def project_version():
    text = (ROOT / "CMakeLists.txt").read_text()
    match = re.search(r"project\(stowsim VERSION ([0-9.]+)", text)
    if not match:
        raise RuntimeError("CMakeLists.txt: project(stowsim VERSION ...) not found")
    return match.group(1)


class CMakeExtension(Extension):
    """stowsim._core, built by CMake rather than by setuptools' compiler."""

    def __init__(self):
        super().__init__("stowsim._core", sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = pathlib.Path(os.environ.get("STOWSIM_WHEEL_BUILD", ROOT / "build-wheel"))
        jobs = os.environ.get("STOWSIM_WHEEL_JOBS", str(os.cpu_count() or 1))
        configure = [
            "cmake", "-S", str(ROOT), "-B", str(build), "-G", "Ninja",
            "-DCMAKE_BUILD_TYPE=Release", "-DSTOWSIM_BUILD_TESTS=OFF",
            "-DSTOWSIM_BUILD_BENCH=OFF", "-DSTOWSIM_BUILD_PYTHON=ON",
            f"-DPython3_EXECUTABLE={sys.executable}",
        ]
        if shutil.which("ccache"):
            configure.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
        subprocess.run(configure, check=True)
        subprocess.run(["cmake", "--build", str(build), "-j", jobs, "--target", "stowsim_python",
                        "stowsim_models", "stowsim"], check=True)

        package = pathlib.Path(self.get_ext_fullpath(ext.name)).parent
        package.mkdir(parents=True, exist_ok=True)
        for module in ("_core", "_models"):
            built = sorted((build / "python" / "stowsim").glob(f"{module}*.so"))
            if len(built) != 1:
                raise RuntimeError(f"expected one {module}*.so in {build}/python/stowsim: {built}")
            shutil.copy2(built[0], package / built[0].name)
        (package / "bin").mkdir(exist_ok=True)
        shutil.copy2(build / "apps" / "stowsim", package / "bin" / "stowsim")
        share = package / "share"
        if share.exists():
            shutil.rmtree(share)
        for data in ("assets", "config", "scenes"):
            shutil.copytree(ROOT / data, share / data)


setup(
    version=project_version(),
    ext_modules=[CMakeExtension()],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)
