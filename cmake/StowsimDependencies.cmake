# Every third-party dependency, found once. All come from Debian packages
# installed by scripts/setup.sh.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(assimp REQUIRED)

# Bullet: the double-precision build, whose pkg-config file also defines
# BT_USE_DOUBLE_PRECISION. Never mix it with the single-precision libraries.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)

# OpenCV: Debian's component -dev packages ship no CMake config, so find the
# modules we use directly.
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
set(STOWSIM_OPENCV_LIBS)
foreach(module core imgproc imgcodecs videoio)
  find_library(OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
  list(APPEND STOWSIM_OPENCV_LIBS ${OPENCV_${module}_LIBRARY})
endforeach()
add_library(stowsim_opencv INTERFACE)
target_include_directories(stowsim_opencv SYSTEM INTERFACE ${OPENCV_INCLUDE_DIR})
target_link_libraries(stowsim_opencv INTERFACE ${STOWSIM_OPENCV_LIBS})
add_library(stowsim::opencv ALIAS stowsim_opencv)

if(STOWSIM_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(STOWSIM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# HDF5 (C library, serial) for the dataset shards, xxHash for content hashes.
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(stowsim_hdf5 INTERFACE)
target_include_directories(stowsim_hdf5 SYSTEM INTERFACE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_link_libraries(stowsim_hdf5 INTERFACE ${HDF5_C_LIBRARIES})
target_compile_definitions(stowsim_hdf5 INTERFACE ${HDF5_C_DEFINITIONS})
add_library(stowsim::hdf5 ALIAS stowsim_hdf5)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)

# libtorch (Debian libtorch-dev, CPU) for model/. Its headers are included as
# SYSTEM so that -Werror does not trip on them; only model/ and the programs
# that use it link stowsim::torch. Where it comes from: -DTorch_DIR=<dir of
# TorchConfig.cmake> or CMAKE_PREFIX_PATH when given (find_package searches them
# before its HINTS), else Debian's libtorch-dev, else the CMake files of the
# Python interpreter's torch (a pip or conda PyTorch: torch.utils.cmake_prefix_path;
# Debian's python3-torch has none). The interpreter is asked on the first
# configure only: Torch_DIR is cached once found.
set(STOWSIM_TORCH_HINTS "")
if(CMAKE_LIBRARY_ARCHITECTURE)
  list(APPEND STOWSIM_TORCH_HINTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/Torch)
endif()
if(NOT Torch_DIR AND Python3_Interpreter_FOUND)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c
                          "import torch.utils; print(torch.utils.cmake_prefix_path)"
                  OUTPUT_VARIABLE STOWSIM_PYTHON_TORCH_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE STOWSIM_PYTHON_TORCH_RESULT ERROR_QUIET)
  if(STOWSIM_PYTHON_TORCH_RESULT EQUAL 0 AND IS_DIRECTORY "${STOWSIM_PYTHON_TORCH_PREFIX}")
    list(APPEND STOWSIM_TORCH_HINTS ${STOWSIM_PYTHON_TORCH_PREFIX})
  endif()
endif()
find_package(Torch REQUIRED HINTS ${STOWSIM_TORCH_HINTS})
add_library(stowsim_torch INTERFACE)
target_include_directories(stowsim_torch SYSTEM INTERFACE ${TORCH_INCLUDE_DIRS})
target_link_libraries(stowsim_torch INTERFACE ${TORCH_LIBRARIES})
add_library(stowsim::torch ALIAS stowsim_torch)
