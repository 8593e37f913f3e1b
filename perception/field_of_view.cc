#include "perception/field_of_view.h"

#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/rng.h"
#include "core/voxel_grid.h"

namespace stowsim::perception {
namespace {

constexpr char kSource[] = "FieldOfViewCrop";
constexpr double kSide = 0.30;       ///< the face is kSide x kSide (m)
constexpr double kHalfSide = 0.15;   ///< y in [-kHalfSide, kHalfSide]
constexpr double kMinDepth = 0.001;  ///< a face corner must be this far in front (m)

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

std::string Fixed(double x) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3f", x);
  return text;
}

void Validate(const cv::Mat& bgr, const CameraIntrinsics& k, const Eigen::Isometry3d& X_BC,
              int size) {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    ThrowInputError(kSource, "bgr.type", bgr.empty() ? "empty" : cv::typeToString(bgr.type()),
                    "must be CV_8UC3 (BGR)");
  }
  if (bgr.cols != k.width || bgr.rows != k.height) {
    ThrowInputError(kSource, "bgr", SizeText(bgr.cols, bgr.rows),
                    "must match the intrinsics " + SizeText(k.width, k.height));
  }
  if (size < 8) ThrowInputError(kSource, "size", std::to_string(size), "must be >= 8");
  if (!X_BC.matrix().allFinite()) {
    ThrowInputError(kSource, "X_BC", "non-finite", "must be a finite pose");
  }
  // z_C is affine in (y, z) on the plane, so the face is in front of the camera
  // when its four corners are.
  const Eigen::Isometry3d X_CB = X_BC.inverse();
  for (const double y : {kHalfSide, -kHalfSide}) {
    for (const double z : {0.0, kSide}) {
      const double z_C = (X_CB * Eigen::Vector3d(0, y, z)).z();
      if (!(z_C > kMinDepth)) {
        ThrowInputError(kSource, "X_BC",
                        "face corner (0, " + Fixed(y) + ", " + Fixed(z) + ") at z_C " + Fixed(z_C),
                        "the plane x = 0 of B must lie in front of the camera (z_C > 1 mm)");
      }
    }
  }
}

}  // namespace

cv::Mat FieldOfViewCrop(const cv::Mat& bgr, const CameraIntrinsics& intrinsics,
                        const Eigen::Isometry3d& X_BC, int size) {
  Validate(bgr, intrinsics, X_BC, size);
  // Crop pixel (c, r, 1) -> plane coordinates (y, z, 1) -> p_C -> image pixel.
  const double step = kSide / size;
  Eigen::Matrix3d plane_from_crop;
  plane_from_crop << -step, 0, kHalfSide - 0.5 * step,  //
      0, -step, kSide - 0.5 * step,                     //
      0, 0, 1;
  // p_C = R_CB (0, y, z) + p_CB = [R_CB e_y, R_CB e_z, p_CB] (y, z, 1).
  const Eigen::Isometry3d X_CB = X_BC.inverse();
  Eigen::Matrix3d camera_from_plane;
  camera_from_plane.col(0) = X_CB.linear().col(1);
  camera_from_plane.col(1) = X_CB.linear().col(2);
  camera_from_plane.col(2) = X_CB.translation();
  const Eigen::Matrix3d image_from_crop = intrinsics.K() * camera_from_plane * plane_from_crop;

  cv::Mat H(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) H.at<double>(r, c) = image_from_crop(r, c);
  cv::Mat crop;
  // WARP_INVERSE_MAP: H maps destination (crop) pixels to source (image) pixels.
  cv::warpPerspective(bgr, crop, H, cv::Size(size, size), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                      cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
  return crop;
}

std::vector<Eigen::Vector3f> FieldOfViewPoints(const PointCloud& cloud, int count, uint64_t seed) {
  if (count < 0) {
    throw std::invalid_argument("FieldOfViewPoints: count = " + std::to_string(count) +
                                ", must be >= 0");
  }
  const Eigen::Vector3d lo = VoxelGridOrigin();  // (0, -0.15, 0)
  const Eigen::Vector3d hi(kSide, kHalfSide, kSide);
  std::vector<size_t> inside;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& p = cloud.p_B[i];
    // Written so that NaN compares false and is left out.
    if (p.x() >= lo.x() && p.x() < hi.x() && p.y() >= lo.y() && p.y() < hi.y() && p.z() >= lo.z() &&
        p.z() < hi.z()) {
      inside.push_back(i);
    }
  }
  std::vector<Eigen::Vector3f> out;
  if (inside.empty() || count == 0) return out;
  out.reserve(count);
  const size_t n = inside.size(), wanted = static_cast<size_t>(count);
  if (n < wanted) {
    for (size_t k = 0; k < wanted; ++k) out.push_back(cloud.p_B[inside[k % n]].cast<float>());
    return out;
  }
  // Partial Fisher-Yates: draw k takes a uniform one of the n - k not yet drawn.
  Rng rng(seed);
  for (size_t k = 0; k < wanted; ++k) {
    const size_t j =
        static_cast<size_t>(rng.UniformInt(static_cast<int64_t>(k), static_cast<int64_t>(n - 1)));
    std::swap(inside[k], inside[j]);
    out.push_back(cloud.p_B[inside[k]].cast<float>());
  }
  return out;
}

}  // namespace stowsim::perception
