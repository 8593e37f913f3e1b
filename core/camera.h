#pragma once
/// @file Pinhole camera intrinsics, OpenCV convention.
///
/// Camera frame C: x right, y down, z forward (optical axis). Pixel (u, v) has
/// its centre at integer coordinates; u grows to the right, v downward.
/// A point p_C projects to u = fx * x / z + cx, v = fy * y / z + cy.
/// Depth images store z (distance along the optical axis), not ray length.

#include <Eigen/Core>

namespace stowsim {

struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;

  /// The 3x3 matrix K.
  Eigen::Matrix3d K() const {
    Eigen::Matrix3d k;
    k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
    return k;
  }
  /// Pixel (u, v) of the point p_C (camera frame, p_C.z() > 0: callers check
  /// that the point is in front of the camera first): u = fx * x / z + cx,
  /// v = fy * y / z + cy, computed in T (double, or float in hot loops).
  template <typename T>
  Eigen::Matrix<T, 2, 1> Project(const Eigen::Matrix<T, 3, 1>& p_C) const {
    const T inv_z = T(1) / p_C.z();
    return {static_cast<T>(fx) * p_C.x() * inv_z + static_cast<T>(cx),
            static_cast<T>(fy) * p_C.y() * inv_z + static_cast<T>(cy)};
  }
  /// Unit-z direction (x/z, y/z, 1) of the ray through pixel (u, v), in C.
  Eigen::Vector3d Ray(double u, double v) const {
    return Eigen::Vector3d((u - cx) / fx, (v - cy) / fy, 1.0);
  }
};

}  // namespace stowsim
