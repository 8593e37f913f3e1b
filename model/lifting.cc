#include "model/lifting.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/voxel_grid.h"
#include "model/internal/math.h"

namespace stowsim::model {
namespace {

constexpr double kFace = 0.30;  // side of the front face and depth of the box (m)
using internal::kPi;

}  // namespace

Eigen::Vector3d LiftCellCenter(int ix, int iy, int iz) {
  const double cell = kFace / kLiftGrid;
  return VoxelGridOrigin() + cell * Eigen::Vector3d(ix + 0.5, iy + 0.5, iz + 0.5);
}

int PatchOfPoint(const Eigen::Vector3d& o_B, const Eigen::Vector3d& q_B, Eigen::Vector2d* crop_uv) {
  if (!o_B.allFinite() || !q_B.allFinite() || !(o_B.x() < 0) || !(q_B.x() >= 0)) {
    throw std::invalid_argument(
        "PatchOfPoint: the camera must be in front of the face (x < 0) "
        "and the point behind it (x >= 0)");
  }
  const double s = -o_B.x() / (q_B.x() - o_B.x());  // where the line meets x = 0
  const Eigen::Vector3d h = o_B + s * (q_B - o_B);
  const double u = (0.15 - h.y()) / kFace * kPatchGrid, v = (kFace - h.z()) / kFace * kPatchGrid;
  if (crop_uv) *crop_uv = Eigen::Vector2d(u, v);
  if (!(u >= 0 && u < kPatchGrid && v >= 0 && v < kPatchGrid)) return kPatchCount;
  return static_cast<int>(v) * kPatchGrid + static_cast<int>(u);
}

Lifting LiftVoxelBox(const Eigen::Vector3d& o_B) {
  if (!o_B.allFinite() || !(o_B.x() < 0)) {
    throw std::invalid_argument("LiftVoxelBox: the camera centre must be finite with x < 0 of B");
  }
  Lifting l;
  l.patch.resize(kLiftCells);
  l.features.assign(static_cast<size_t>(kLiftFeatures) * kLiftCells, 0.0f);
  for (int ix = 0; ix < kLiftGrid; ++ix) {
    for (int iy = 0; iy < kLiftGrid; ++iy) {
      for (int iz = 0; iz < kLiftGrid; ++iz) {
        const int cell = LiftIndex(ix, iy, iz);
        const Eigen::Vector3d q = LiftCellCenter(ix, iy, iz);
        Eigen::Vector2d uv;
        const int patch = PatchOfPoint(o_B, q, &uv);
        l.patch[cell] = patch;
        const bool outside = patch == kPatchCount;
        const double s = -o_B.x() / (q.x() - o_B.x());
        const double d = (1 - s) * (q - o_B).norm() / kFace;
        const double u = outside ? 0 : uv.x() - std::floor(uv.x()) - 0.5;
        const double v = outside ? 0 : uv.y() - std::floor(uv.y()) - 0.5;
        const Eigen::Vector3d c = (q - VoxelGridOrigin()) / kFace * 2 - Eigen::Vector3d::Ones();
        const double f[kLiftFeatures] = {d,
                                         u,
                                         v,
                                         c.x(),
                                         c.y(),
                                         c.z(),
                                         std::sin(kPi * d),
                                         std::cos(kPi * d),
                                         std::sin(2 * kPi * d),
                                         std::cos(2 * kPi * d),
                                         std::sin(kPi * u),
                                         std::cos(kPi * u),
                                         std::sin(kPi * v),
                                         std::cos(kPi * v),
                                         outside ? 1.0 : 0.0,
                                         std::cos(kPi * c.x())};
        for (int k = 0; k < kLiftFeatures; ++k) {
          l.features[static_cast<size_t>(k) * kLiftCells + cell] = static_cast<float>(f[k]);
        }
      }
    }
  }
  return l;
}

}  // namespace stowsim::model
