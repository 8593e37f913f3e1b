#pragma once
/// @file The camera maths between OpenCV intrinsics and OpenGL clip space.

#include <Eigen/Core>

#include "core/camera.h"

namespace stowsim::sim::internal {

/// The projection from camera frame C (OpenCV convention) to OpenGL clip
/// space for a `intrinsics.width` x `intrinsics.height` viewport.
///
/// Pixel centres land exactly: a point projecting to pixel (u, v) has
/// NDC_x = 2 (u + 0.5) / W - 1 and NDC_y = 2 (v + 0.5) / H - 1. The y axis is
/// not flipped, so GL window row j holds image row v = j and glReadPixels
/// (which returns the bottom GL row first) yields the image top row first.
/// Depth maps z = near_m to NDC -1 and z = far_m to NDC +1.
Eigen::Matrix4d ClipFromCamera(const CameraIntrinsics& intrinsics, double near_m, double far_m);

/// Metric depth z (m along the optical axis) for a window depth d in [0, 1]
/// written through ClipFromCamera with the same near/far; 0 where d >= 1
/// (nothing was hit).
inline float MetricDepthFromWindow(float d, double near_m, double far_m) {
  if (d >= 1.0f) return 0.0f;
  const double z_ndc = 2.0 * static_cast<double>(d) - 1.0;
  return static_cast<float>(2.0 * far_m * near_m / ((far_m + near_m) - z_ndc * (far_m - near_m)));
}

}  // namespace stowsim::sim::internal
