cmake_minimum_required(VERSION 3.22)
project(stowsim VERSION 0.1.0 LANGUAGES C CXX)

option(STOWSIM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(STOWSIM_BUILD_BENCH "Build the benchmarks in bench/" ON)
set(STOWSIM_SANITIZE "" CACHE STRING "Sanitizer for our targets (e.g. address, undefined)")
# The Python package (python/, docs/python.md): on by default when pybind11 is
# found. Debian's /usr/bin/python3 is the interpreter (a python3 earlier on the
# PATH, e.g. pyenv's, lacks Debian's numpy, h5py and torch).
set(STOWSIM_PYTHON /usr/bin/python3 CACHE FILEPATH "Python interpreter for the package and its tests")
set(PYTHON_EXECUTABLE ${STOWSIM_PYTHON} CACHE FILEPATH "" FORCE)
find_package(pybind11 CONFIG QUIET)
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
    message(FATAL_ERROR "STOWSIM_BUILD_PYTHON needs pybind11 (apt-get install pybind11-dev python3-dev)")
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
