#include "perception/observation.h"

#include "core/errors.h"

namespace stowsim::perception {
namespace {

std::string SizeText(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows); }

}  // namespace

void ValidateObservation(const Observation& obs, const std::string& source) {
  const CameraIntrinsics& k = obs.intrinsics;
  const std::string expected = std::to_string(k.width) + "x" + std::to_string(k.height);
  if (obs.depth.empty() || obs.depth.type() != CV_32FC1) {
    ThrowInputError(source, "depth", obs.depth.empty() ? "empty" : "type " + std::to_string(obs.depth.type()),
                    "must be a CV_32FC1 image in metres");
  }
  if (obs.depth.cols != k.width || obs.depth.rows != k.height) {
    ThrowInputError(source, "depth", SizeText(obs.depth), "must match the intrinsics " + expected);
  }
  if (obs.mask.empty() || obs.mask.type() != CV_8UC1) {
    ThrowInputError(source, "mask", obs.mask.empty() ? "missing" : "type " + std::to_string(obs.mask.type()),
                    "must be an 8-bit single-channel id image");
  }
  if (obs.mask.size() != obs.depth.size()) {
    ThrowInputError(source, "mask", SizeText(obs.mask), "must match the depth image " + SizeText(obs.depth));
  }
  for (int v = 0; v < obs.mask.rows; ++v) {
    const uint8_t* row = obs.mask.ptr<uint8_t>(v);
    for (int u = 0; u < obs.mask.cols; ++u) {
      if ((row[u] >= 1 && row[u] <= kNumWallFaces) || row[u] >= kFirstItemId) return;
    }
  }
  ThrowInputError(source, "mask", "empty", "must label at least one wall or object");
}

}  // namespace stowsim::perception
