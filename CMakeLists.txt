cmake_minimum_required(VERSION 3.22)
project(stowsim VERSION 0.1.0 LANGUAGES C CXX)

option(STOWSIM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(STOWSIM_BUILD_BENCH "Build the benchmarks in bench/" ON)
set(STOWSIM_SANITIZE "" CACHE STRING "Sanitizer for our targets (e.g. address, undefined)")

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
# validator/ and generator/ join the build once their CMakeLists exist.
foreach(module perception validator generator model)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
add_subdirectory(apps)
add_subdirectory(tools)
if(STOWSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STOWSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# Every module links only what DESIGN.md §2 allows (configure fails otherwise).
stowsim_check_module_dependencies()
