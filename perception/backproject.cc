#include "perception/backproject.h"

#include <algorithm>
#include <cmath>

namespace stowsim::perception {
namespace {

/// Largest depth step between neighbouring pixels that still counts as one
/// surface, as a fraction of the depth: 5 % per pixel admits surfaces seen up
/// to about 88 degrees from their normal at fx = 525 px.
constexpr float kMaxJumpPerPixel = 0.05f;

/// The camera-frame point image: p_C per pixel, z = 0 where there is no return.
struct PointImage {
  int width = 0, height = 0;
  std::vector<Eigen::Vector3f> p_C;

  const Eigen::Vector3f& at(int u, int v) const { return p_C[static_cast<size_t>(v) * width + u]; }
};

PointImage CameraPoints(const cv::Mat& depth, const CameraIntrinsics& k) {
  PointImage image;
  image.width = depth.cols;
  image.height = depth.rows;
  image.p_C.assign(static_cast<size_t>(depth.cols) * depth.rows, Eigen::Vector3f::Zero());
  const float inv_fx = static_cast<float>(1.0 / k.fx), inv_fy = static_cast<float>(1.0 / k.fy);
  const float cx = static_cast<float>(k.cx), cy = static_cast<float>(k.cy);
  for (int v = 0; v < depth.rows; ++v) {
    const float* row = depth.ptr<float>(v);
    const float y = (static_cast<float>(v) - cy) * inv_fy;
    Eigen::Vector3f* out = &image.p_C[static_cast<size_t>(v) * depth.cols];
    for (int u = 0; u < depth.cols; ++u) {
      const float z = row[u];
      if (!(z > 0) || !std::isfinite(z)) continue;
      out[u] = Eigen::Vector3f(z * (static_cast<float>(u) - cx) * inv_fx, z * y, z);
    }
  }
  return image;
}

/// Whether pixels a and b (`span` pixels apart) look like one surface.
bool SameSurface(const PointImage& image, const cv::Mat& mask, int ua, int va, int ub, int vb,
                 int span) {
  const float za = image.at(ua, va).z(), zb = image.at(ub, vb).z();
  if (za <= 0 || zb <= 0) return false;
  if (mask.at<uint8_t>(va, ua) != mask.at<uint8_t>(vb, ub)) return false;
  return std::abs(za - zb) <= kMaxJumpPerPixel * std::min(za, zb) * static_cast<float>(span);
}

/// Camera-frame normal at (u, v) from central differences `step` pixels away,
/// oriented toward the camera; zero when a neighbour is unusable.
Eigen::Vector3f CentralNormal(const PointImage& image, const cv::Mat& mask, int u, int v,
                              int step) {
  if (u - step < 0 || u + step >= image.width || v - step < 0 || v + step >= image.height) {
    return Eigen::Vector3f::Zero();
  }
  const int span = 2 * step;
  if (!SameSurface(image, mask, u - step, v, u + step, v, span) ||
      !SameSurface(image, mask, u, v - step, u, v + step, span) ||
      !SameSurface(image, mask, u, v, u + step, v, step) ||
      !SameSurface(image, mask, u, v, u, v + step, step)) {
    return Eigen::Vector3f::Zero();
  }
  const Eigen::Vector3f du = image.at(u + step, v) - image.at(u - step, v);
  const Eigen::Vector3f dv = image.at(u, v + step) - image.at(u, v - step);
  Eigen::Vector3f n = du.cross(dv);
  const float norm = n.norm();
  if (!(norm > 0)) return Eigen::Vector3f::Zero();
  n /= norm;
  // The camera sits at the origin of C: face the normal toward it.
  if (n.dot(image.at(u, v)) > 0) n = -n;
  return n;
}

}  // namespace

PointCloud BackProject(const Observation& observation) {
  CheckObservation(observation).ThrowInputErrorIfAny("observation");
  const cv::Mat& depth = observation.depth;
  const cv::Mat& mask = observation.mask;
  const PointImage image = CameraPoints(depth, observation.intrinsics);

  size_t count = 0;
  for (const Eigen::Vector3f& p : image.p_C) count += p.z() > 0;
  PointCloud cloud;
  cloud.p_B.reserve(count);
  cloud.n_B.reserve(count);
  cloud.id.reserve(count);
  cloud.pixel.reserve(count);

  const Eigen::Matrix3d R_BC = observation.X_BC.linear();
  const Eigen::Vector3d p_BC = observation.X_BC.translation();
  for (int v = 0; v < image.height; ++v) {
    const uint8_t* ids = mask.ptr<uint8_t>(v);
    for (int u = 0; u < image.width; ++u) {
      const Eigen::Vector3f& p_C = image.at(u, v);
      if (!(p_C.z() > 0)) continue;
      Eigen::Vector3f n_C = CentralNormal(image, mask, u, v, 2);
      if (n_C.isZero()) n_C = CentralNormal(image, mask, u, v, 1);
      cloud.p_B.push_back(R_BC * p_C.cast<double>() + p_BC);
      cloud.n_B.push_back(R_BC * n_C.cast<double>());
      cloud.id.push_back(ids[u]);
      cloud.pixel.push_back(v * image.width + u);
    }
  }
  return cloud;
}

}  // namespace stowsim::perception
