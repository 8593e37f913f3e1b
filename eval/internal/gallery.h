#pragma once
/// @file The report's gallery: blades drawn into the observed view and into a
/// render of the reconstruction, embedded as PNG data URIs. Frames: points in
/// the bin frame B, the camera as in core/camera.h (X_CB = X_BC⁻¹).

#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/blade.h"
#include "core/camera.h"
#include "eval/evaluation.h"

namespace stowsim::eval::internal {

/// Pixel of the point p_B through the camera (K, X_CB), with
/// CameraIntrinsics::Project; false when the point is not in front of the
/// camera (camera-frame z <= 1e-6 m).
bool ProjectPoint(const CameraIntrinsics& K, const Eigen::Isometry3d& X_CB,
                  const Eigen::Vector3d& p_B, cv::Point2f* uv);

/// RFC 4648 base64 of `bytes`, padded.
std::string Base64(const std::vector<uchar>& bytes);
/// "data:image/png;base64,..." of `image`. Throws std::runtime_error when PNG
/// encoding fails.
std::string PngDataUri(const cv::Mat& image);

/// The observed RGB view with the top kGalleryBlades blades as translucent
/// plates, rank 1 on top, each labelled at its tip.
cv::Mat DrawBladesOnRgb(const GalleryScene& g, const BladeSpec& blade);

/// The reconstruction rendered from the observation camera, with the voxel
/// centres the blades occupy as green dots. Throws if OSMesa is unavailable.
cv::Mat DrawReconstruction(const GalleryScene& g, const BladeSpec& blade);

/// The gallery section of the HTML page. When the reconstruction cannot be
/// rendered, those pictures are left out and a note is appended to `notes`.
std::string GallerySection(const Evaluation& e, std::vector<std::string>* notes);

}  // namespace stowsim::eval::internal
