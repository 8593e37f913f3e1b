#pragma once
/// @file One RGB-D view from outside a shard: what a real cell has (docs/predictions.md,
/// "Your own images"), or what `stowsim export-episode` writes of an episode.
///
/// A view folder holds
///   rgb.png      8-bit colour, W x H
///   depth.npy    float32 or float64 depth along the optical axis (H x W, C
///                order), `depth_scale` metres per unit (default 1: metres);
///                0 or non-finite = no return; or, when there is no depth.npy,
///   depth.png    16-bit, `depth_scale` metres per unit (default 0.0001: the
///                0.1 mm units stowsim writes), 0 = no return
///   mask.png     optional 8-bit instance ids (perception/segmentation.h:
///                0 background, 1..5 walls, 6 lip, 10 + k object k)
///   camera.yaml  K: [fx, 0, cx, 0, fy, cy, 0, 0, 1] (row-major, pixel centres
///                at integers), X_BC: [x, y, z, qw, qx, qy, qz] (the camera
///                pose in the bin frame B, m), pod: {width, height, depth,
///                lip_height, wall_thickness, lip_thickness} (m; the last three
///                default to core/pod_geometry.h's), depth_scale (optional)
/// Nothing in it is simulator knowledge: no scene, no true meshes.

#include <string>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/pod_geometry.h"

namespace stowsim::io {

struct RgbdView {
  cv::Mat rgb;    ///< CV_8UC3, BGR (OpenCV's order)
  cv::Mat depth;  ///< CV_32FC1, metres, 0 = no return
  cv::Mat mask;   ///< CV_8UC1 instance ids; empty when the folder has no mask.png
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  PodGeometry pod;
};

/// Reads a view folder (layout above). Throws InputError "<file>: <field> =
/// <value>, <rule>" when a file is missing or unreadable, when camera.yaml
/// lacks K, X_BC or pod or has a bad value (K not [fx, 0, cx, 0, fy, cy, 0, 0,
/// 1] with fx, fy > 0; a quaternion of norm 0; pod sizes not > 0), when the
/// images' sizes disagree with each other or with K (its principal point
/// more than 20 % of the image size from the centre), when depth.npy is not a
/// 2-D float array, or when the depth has no finite positive value at all.
RgbdView ReadRgbdFolder(const std::string& dir);

/// Writes `dir`/camera.yaml (K, X_BC, pod; no depth_scale) atomically; with
/// rgb.png, mask.png (io::WriteSceneDirectory) and depth.npy (WriteDepthNpy:
/// float32 metres, exact) the folder ReadRgbdFolder reads.
void WriteRgbdCamera(const std::string& dir, const CameraIntrinsics& intrinsics,
                     const Eigen::Isometry3d& X_BC, const PodGeometry& pod);
void WriteDepthNpy(const std::string& path, const cv::Mat& depth_m);

/// A 2-D little-endian float32 or float64 .npy array (NumPy format 1.0 to 3.0,
/// C order) as CV_32FC1. Throws InputError naming the file otherwise.
cv::Mat ReadDepthNpy(const std::string& path);

}  // namespace stowsim::io
