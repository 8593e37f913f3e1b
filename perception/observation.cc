#include "perception/observation.h"

#include <cmath>
#include <string>

namespace stowsim::perception {
namespace {

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}
std::string SizeText(const cv::Mat& m) { return SizeText(m.cols, m.rows); }

/// "CV_8UC3"-style name of an OpenCV type, "empty" for an empty image.
std::string TypeText(const cv::Mat& m) { return m.empty() ? "empty" : cv::typeToString(m.type()); }

std::string Number(double x) {
  std::string s = std::to_string(x);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

bool LabelsWallOrObject(const cv::Mat& mask) {
  for (int v = 0; v < mask.rows; ++v) {
    const uint8_t* row = mask.ptr<uint8_t>(v);
    for (int u = 0; u < mask.cols; ++u) {
      if ((row[u] >= 1 && row[u] <= kNumWallFaces) || row[u] >= kFirstItemId) return true;
    }
  }
  return false;
}

}  // namespace

OptionChecks CheckObservation(const Observation& observation) {
  OptionChecks checks;
  const CameraIntrinsics& k = observation.intrinsics;
  checks.Require(k.width > 0 && k.height > 0, "intrinsics", SizeText(k.width, k.height),
                 "width and height must be > 0");
  const std::pair<const char*, double> focal[] = {{"intrinsics.fx", k.fx}, {"intrinsics.fy", k.fy}};
  for (const auto& [field, value] : focal) {
    checks.Require(value > 0 && std::isfinite(value), field, Number(value),
                   "must be finite and > 0");
  }
  checks.Require(std::isfinite(k.cx) && std::isfinite(k.cy), "intrinsics.cx/cy",
                 Number(k.cx) + "/" + Number(k.cy), "must be finite");
  checks.Require(observation.X_BC.matrix().allFinite(), "X_BC", "non-finite",
                 "must be a finite pose");

  const std::string expected = SizeText(k.width, k.height);
  const cv::Mat& depth = observation.depth;
  checks.Require(depth.type() == CV_32FC1 && !depth.empty(), "depth.type", TypeText(depth),
                 "must be CV_32FC1 (metres)");
  checks.Require(depth.cols == k.width && depth.rows == k.height, "depth", SizeText(depth),
                 "must match the intrinsics " + expected);
  const cv::Mat& mask = observation.mask;
  const bool mask_ok = checks.Require(mask.type() == CV_8UC1 && !mask.empty(), "mask.type",
                                      TypeText(mask), "must be CV_8UC1 (instance ids)") &&
                       checks.Require(mask.cols == k.width && mask.rows == k.height, "mask",
                                      SizeText(mask), "must match the intrinsics " + expected);
  if (mask_ok) {
    checks.Require(LabelsWallOrObject(mask), "mask", "empty",
                   "must label at least one wall or object");
  }
  return checks;
}

}  // namespace stowsim::perception
