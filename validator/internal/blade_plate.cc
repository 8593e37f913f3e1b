#include "validator/internal/blade_plate.h"

#include <algorithm>
#include <cmath>

namespace stowsim::validator::internal {

Eigen::Isometry3d PlateBodyPose(const BladePlacement& placement, double length) {
  return placement.X_BP * Eigen::Translation3d(placement.extension - length / 2, 0, 0);
}

BladePlacement PlacementFromPlateBody(const Eigen::Isometry3d& X_BS, double extension,
                                      double length) {
  BladePlacement placement;
  placement.X_BP = X_BS * Eigen::Translation3d(-(extension - length / 2), 0, 0);
  placement.extension = extension;
  return placement;
}

std::vector<Eigen::Vector3d> PlateSamplesInS(const BladeSpec& blade) {
  std::vector<Eigen::Vector3d> samples_S;
  const double L = blade.max_extension;
  const int nx = std::max(2, static_cast<int>(std::ceil(L / 0.01)) + 1);
  for (int i = 0; i < nx; ++i) {
    const double x = -L / 2 + L * i / (nx - 1);
    for (const double z : {-blade.height / 2, 0.0, blade.height / 2})
      for (const double y : {-blade.thickness / 2, blade.thickness / 2})
        samples_S.emplace_back(x, y, z);
  }
  return samples_S;
}

}  // namespace stowsim::validator::internal
