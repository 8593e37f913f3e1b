stowsim_module(core
  SOURCES atomic_file.cc blade.cc config_reader.cc errors.cc geometry.cc parallel.cc
          counter_rng.cc option_checks.cc output_lock.cc pod_geometry.cc progress.cc rng.cc
          share_dir.cc urdf_file.cc
  DEPS Eigen3::Eigen yaml-cpp PkgConfig::URDFDOM nlohmann_json::nlohmann_json Threads::Threads
       ${CMAKE_DL_LIBS})
# The source tree: the last place StowsimRoot() looks for assets/ and scenes/.
target_compile_definitions(stowsim_core PRIVATE STOWSIM_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
# The version string, from project(VERSION), as core/version.h in the build tree.
configure_file(version.h.in ${PROJECT_BINARY_DIR}/generated/core/version.h @ONLY)
target_include_directories(stowsim_core PUBLIC ${PROJECT_BINARY_DIR}/generated)
