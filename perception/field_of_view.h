#pragma once
/// @file The inputs of the paper's image and point-cloud baselines (RGB FM,
/// PC FM): what the camera sees of the voxel box (core/voxel_grid.h).
///
/// Frames: bin frame B (DESIGN.md §3), camera C in OpenCV convention
/// (core/camera.h); X_BC is the camera pose in B. The voxel box is
/// x in [0, 0.30], y in [-0.15, 0.15], z in [0, 0.30] of B, metres; its front
/// face is the plane x = 0 of B over the same y and z.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "perception/backproject.h"

namespace stowsim::perception {

/// The front face of the voxel box rectified into a `size` x `size` CV_8UC3
/// image (BGR, like `bgr`): crop pixel centre (c, r) shows the image point onto
/// which p_B = (0, 0.15 - 0.30 (c + 0.5) / size, 0.30 - 0.30 (r + 0.5) / size)
/// projects, so columns run toward -y of B (the camera's right) and rows
/// downward in z. One homography from the plane into the image (K and X_BC),
/// bilinear sampling; pixels that fall outside the image are black.
///
/// Crop columns c and size - 1 - c show (0, y, z) and (0, -y, z): mirroring B
/// in y (the voxel augmentation MirrorY) is exactly a horizontal flip of the
/// crop (cv::flip(crop, crop, 1)) for points on the plane x = 0. Points behind
/// the plane are seen along the camera's rays and mirror exactly only when the
/// camera pose is itself mirror-symmetric.
///
/// Throws InputError "FieldOfViewCrop: <field> = <value>, <rule>" when `bgr` is
/// not a non-empty CV_8UC3 image, its size disagrees with the intrinsics,
/// `size` < 8, X_BC is not finite, or a corner of the face is not in front of
/// the camera (z_C <= 1 mm).
cv::Mat FieldOfViewCrop(const cv::Mat& bgr, const CameraIntrinsics& intrinsics,
                        const Eigen::Isometry3d& X_BC, int size);

/// `count` points of `cloud` (BackProject()) that lie in the voxel box, as
/// float p_B in metres. The box is half-open like the voxel cells:
/// 0 <= x < 0.30, -0.15 <= y < 0.15, 0 <= z < 0.30 (non-finite points are
/// outside).
///
/// With n >= count points inside, `count` distinct ones drawn without
/// replacement with Rng(seed) (a partial Fisher-Yates shuffle of the inside
/// points in cloud order), returned in draw order; the same cloud and seed
/// always give the same points in the same order. With 0 < n < count, all n in
/// cloud (pixel) order, repeated cyclically up to `count` (point i is inside
/// point i mod n; no draw). With n = 0, or count = 0, an empty vector.
/// Throws std::invalid_argument for count < 0.
std::vector<Eigen::Vector3f> FieldOfViewPoints(const PointCloud& cloud, int count, uint64_t seed);

}  // namespace stowsim::perception
