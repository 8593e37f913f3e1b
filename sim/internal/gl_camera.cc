#include "sim/internal/gl_camera.h"

namespace stowsim::sim::internal {

Eigen::Matrix4d ClipFromCamera(const CameraIntrinsics& intrinsics, double near_m, double far_m) {
  const double w = intrinsics.width;
  const double h = intrinsics.height;
  // With clip_w = z: NDC_x = (2 fx x / z + 2 cx + 1) / W - 1 = 2 (u + 0.5) / W - 1, and
  // likewise for y with v.
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2.0 * intrinsics.fx / w;
  P(0, 2) = (2.0 * intrinsics.cx + 1.0 - w) / w;
  P(1, 1) = 2.0 * intrinsics.fy / h;
  P(1, 2) = (2.0 * intrinsics.cy + 1.0 - h) / h;
  P(2, 2) = (far_m + near_m) / (far_m - near_m);
  P(2, 3) = -2.0 * far_m * near_m / (far_m - near_m);
  P(3, 2) = 1.0;
  return P;
}

}  // namespace stowsim::sim::internal
