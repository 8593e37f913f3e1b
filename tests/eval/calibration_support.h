#pragma once
/// @file Test support for the calibration suites (calibration_test.cc,
/// calibration_dataset_test.cc): the shipped figures file, a file's text and
/// the options both suites calibrate with.

#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "eval/calibration.h"

namespace stowsim::testing {

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string PaperProductionPath() {
  return std::string(STOWSIM_SOURCE_ROOT) + "/config/paper_production.yaml";
}

inline eval::CalibrateOptions CalibrationOptions(std::vector<std::string> dirs,
                                                 int bootstrap = 200) {
  eval::CalibrateOptions o;
  o.data_dirs = std::move(dirs);
  o.bootstrap = bootstrap;
  o.seed = 17;
  o.threads = 2;
  return o;
}

}  // namespace stowsim::testing
