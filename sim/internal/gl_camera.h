#pragma once
/// @file The camera maths between OpenCV intrinsics and OpenGL clip space.

#include <cstddef>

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

/// MetricDepthFromWindow() over `count` values in place, bit-identical to it;
/// written without a branch so that the compiler vectorises it.
inline void MetricDepthFromWindow(float* d, size_t count, double near_m, double far_m) {
  const double numerator = 2.0 * far_m * near_m, sum = far_m + near_m, span = far_m - near_m;
  for (size_t i = 0; i < count; ++i) {
    const float window = d[i];
    const double z_ndc = 2.0 * static_cast<double>(window) - 1.0;
    const float z = static_cast<float>(numerator / (sum - z_ndc * span));
    d[i] = window >= 1.0f ? 0.0f : z;
  }
}

}  // namespace stowsim::sim::internal
