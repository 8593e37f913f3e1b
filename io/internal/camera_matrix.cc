#include "io/internal/camera_matrix.h"

#include <charconv>
#include <cmath>

#include "core/errors.h"

namespace stowsim::io::internal {

std::string ShortestNumber(double v) {
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

CameraIntrinsics IntrinsicsOfImage(const double* K, int width, int height, const std::string& file,
                                   const std::string& field) {
  const double dx = std::abs(K[2] - (width - 1) / 2.0);
  const double dy = std::abs(K[5] - (height - 1) / 2.0);
  if (dx > 0.2 * width || dy > 0.2 * height) {
    ThrowInputError(file, field, std::to_string(width) + " x " + std::to_string(height),
                    "must be the size K was made for: its principal point (" +
                        ShortestNumber(K[2]) + ", " + ShortestNumber(K[5]) +
                        ") must lie within 20% of the image size from its centre");
  }
  CameraIntrinsics intrinsics;
  intrinsics.width = width;
  intrinsics.height = height;
  intrinsics.fx = K[0];
  intrinsics.cx = K[2];
  intrinsics.fy = K[4];
  intrinsics.cy = K[5];
  return intrinsics;
}

}  // namespace stowsim::io::internal
