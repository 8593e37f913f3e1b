#include "model/pose_codec.h"

#include <algorithm>

#include <Eigen/Geometry>

namespace stowsim::model {
namespace {

const Eigen::Vector3d kCentre(0.15, 0.0, 0.15);
constexpr double kScale = 0.15;
constexpr double kMaxExtension = 0.30;

}  // namespace

PoseVector EncodePose(const BladePlacement& placement) {
  PoseVector v{};
  const Eigen::Vector3d t = (placement.X_BP.translation() - kCentre) / kScale;
  const Eigen::Matrix3d r = placement.X_BP.rotation();
  for (int i = 0; i < 3; ++i) {
    v[i] = static_cast<float>(t[i]);
    v[3 + i] = static_cast<float>(r(i, 0));
    v[6 + i] = static_cast<float>(r(i, 1));
  }
  v[9] = static_cast<float>(placement.extension / kScale - 1.0);
  return v;
}

BladePlacement DecodePose(const float* v) {
  BladePlacement p;
  Eigen::Vector3d t, a, b;
  for (int i = 0; i < 3; ++i) {
    t[i] = v[i];
    a[i] = v[3 + i];
    b[i] = v[6 + i];
  }
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  if (a.norm() > 1e-6) {
    const Eigen::Vector3d c0 = a.normalized();
    const Eigen::Vector3d b_perp = b - c0.dot(b) * c0;
    if (b_perp.norm() > 1e-6) {
      const Eigen::Vector3d c1 = b_perp.normalized();
      r.col(0) = c0;
      r.col(1) = c1;
      r.col(2) = c0.cross(c1);
    }
  }
  p.X_BP.linear() = r;
  p.X_BP.translation() = kCentre + kScale * t;
  p.extension = std::clamp((static_cast<double>(v[9]) + 1.0) * kScale, 0.0, kMaxExtension);
  return p;
}

BladePlacement MirrorPlacementY(const BladePlacement& placement) {
  const Eigen::Matrix3d m = Eigen::Vector3d(1, -1, 1).asDiagonal();
  BladePlacement out = placement;
  out.X_BP.linear() = m * placement.X_BP.linear() * m;
  out.X_BP.translation() = m * placement.X_BP.translation();
  return out;
}

Eigen::Vector3f NormalisePoint(const Eigen::Vector3f& p_B) {
  return (p_B - kCentre.cast<float>()) / static_cast<float>(kScale);
}

}  // namespace stowsim::model
