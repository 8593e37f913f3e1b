cmake_minimum_required(VERSION 3.22)
project(stowsim VERSION 0.1.0 LANGUAGES C CXX)

option(STOWSIM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(STOWSIM_BUILD_BENCH "Build the benchmarks in bench/" ON)
set(STOWSIM_SANITIZE "" CACHE STRING "Sanitizer for our targets (e.g. address, undefined)")
# The Python package (python/, docs/python.md) and its tests: on by default
# when pybind11 is found. The interpreter (Python3_EXECUTABLE, also the one the
# pytest tests run) is the one given with -DPython3_EXECUTABLE=..., else that of
# an activated venv or conda environment, else Debian's /usr/bin/python3 where
# it exists (a python3 earlier on the PATH, e.g. pyenv's, lacks Debian's numpy,
# h5py and torch), else the first python3 on the PATH. A hint, not forced: the
# user's choice always wins.
if(NOT DEFINED Python3_EXECUTABLE AND NOT DEFINED Python3_ROOT_DIR
   AND NOT DEFINED ENV{Python3_ROOT_DIR} AND NOT DEFINED ENV{VIRTUAL_ENV}
   AND NOT DEFINED ENV{CONDA_PREFIX} AND EXISTS /usr/bin/python3)
  set(Python3_ROOT_DIR /usr)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  # Found after Python3, pybind11 builds for that interpreter (its FindPython mode).
  find_package(pybind11 CONFIG QUIET)
endif()
option(STOWSIM_BUILD_PYTHON "Build the Python package stowsim (pybind11)" ${pybind11_FOUND})
set(STOWSIM_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where cmake --install puts the package, relative to the prefix")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(StowsimDependencies)
include(StowsimTargets)

# Where the CLI and the tests find assets/ and scenes/ when not told otherwise.
set(STOWSIM_SOURCE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(perception)
add_subdirectory(validator)
add_subdirectory(generator)
add_subdirectory(eval)
add_subdirectory(model)
add_subdirectory(apps)
add_subdirectory(tools)
if(STOWSIM_BUILD_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "STOWSIM_BUILD_PYTHON needs Python 3 with its headers and pybind11 "
            "(apt-get install python3-dev pybind11-dev; Python3_EXECUTABLE = "
            "${Python3_EXECUTABLE})")
  endif()
  add_subdirectory(python)
endif()
if(STOWSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STOWSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# Every module links and #includes only what DESIGN.md §2 allows (the table:
# cmake/StowsimModules.cmake); configure fails otherwise, and the build checks
# the includes again when a module's file changes (target stowsim_include_check).
stowsim_check_module_dependencies()
include(StowsimIncludeCheck)
stowsim_check_includes(${CMAKE_CURRENT_SOURCE_DIR})
stowsim_include_check_target(${CMAKE_CURRENT_SOURCE_DIR})
