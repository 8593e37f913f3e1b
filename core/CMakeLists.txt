stowsim_module(core
  SOURCES atomic_file.cc blade.cc config_reader.cc errors.cc geometry.cc parallel.cc
          counter_rng.cc pod_geometry.cc progress.cc rng.cc
  DEPS Eigen3::Eigen yaml-cpp PkgConfig::URDFDOM nlohmann_json::nlohmann_json Threads::Threads)
# The version string, from project(VERSION), as core/version.h in the build tree.
configure_file(version.h.in ${PROJECT_BINARY_DIR}/generated/core/version.h @ONLY)
target_include_directories(stowsim_core PUBLIC ${PROJECT_BINARY_DIR}/generated)
