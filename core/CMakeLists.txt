stowsim_module(core
  SOURCES atomic_file.cc blade.cc config_reader.cc errors.cc geometry.cc pod_geometry.cc rng.cc
  DEPS Eigen3::Eigen yaml-cpp PkgConfig::URDFDOM nlohmann_json::nlohmann_json)
