#include "validator/internal/fabric_wall.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stowsim::validator::internal {

using Eigen::Vector3d;

double FabricWall::Penetration(Vector3d p_BQ) const {
  if (p_BQ.x() < 0 && p_BQ.x() >= -rim) p_BQ.x() = 0;  // on the rim: the wall's front edge
  const Vector3d p_OQ = p_BQ - p_BO;
  const double u = p_OQ.dot(du_B) / du_B.squaredNorm(), v = p_OQ.dot(dv_B) / dv_B.squaredNorm();
  if (u < 0 || u > 1 || v < 0 || v > 1) return -std::numeric_limits<double>::infinity();
  const double fu = u * (nodes - 1), fv = v * (nodes - 1);
  const int i = std::min(static_cast<int>(fu), nodes - 2);
  const int j = std::min(static_cast<int>(fv), nodes - 2);
  const double a = fu - i, b = fv - j;
  const std::vector<double>& d = displacement;
  const double settled = (1 - a) * (1 - b) * d[j * nodes + i] + a * (1 - b) * d[j * nodes + i + 1] +
                         (1 - a) * b * d[(j + 1) * nodes + i] + a * b * d[(j + 1) * nodes + i + 1];
  return p_OQ.dot(n_B) - settled;
}

std::vector<FabricWall> FabricWallsFromScene(const sim::Scene& scene) {
  std::vector<FabricWall> walls;
  for (int f = 0; f < kNumWallFaces; ++f) {
    const auto face = static_cast<WallFace>(f);
    if (face == WallFace::kBottom) continue;  // the shelf is rigid (a Bullet box)
    const TriangleMesh& settled = scene.walls[f];
    FabricWall wall;
    wall.face = face;
    wall.rim = face == WallFace::kBack ? 0.0 : kRimDepth;
    wall.nodes = static_cast<int>(std::lround(std::sqrt(settled.vertices.size())));
    const int n = wall.nodes;
    if (n < 2 || static_cast<size_t>(n * n) != settled.vertices.size()) continue;
    const TriangleMesh nominal = scene.pod.NominalWall(face, n);
    wall.n_B = PodGeometry::OutwardNormal(face);
    wall.p_BO = nominal.vertices.front();
    wall.du_B = nominal.vertices[n - 1] - wall.p_BO;
    wall.dv_B = nominal.vertices[(n - 1) * n] - wall.p_BO;
    for (size_t k = 0; k < settled.vertices.size(); ++k)
      wall.displacement.push_back((settled.vertices[k] - nominal.vertices[k]).dot(wall.n_B));
    walls.push_back(std::move(wall));
  }
  return walls;
}

WallPress PressPlateIntoWalls(const std::vector<FabricWall>& walls,
                              const std::vector<Vector3d>& samples_S, const Eigen::Isometry3d& X_BS,
                              double stiffness) {
  WallPress press;
  for (const FabricWall& wall : walls) {
    // M: the penetration-weighted centroid of the samples beyond the surface.
    double deepest = 0, weight = 0;
    Vector3d p_BM = Vector3d::Zero();
    for (const Vector3d& p_SQ : samples_S) {
      const Vector3d p_BQ = X_BS * p_SQ;
      const double penetration = wall.Penetration(p_BQ);
      if (!(penetration > 0)) continue;
      deepest = std::max(deepest, penetration);
      p_BM += penetration * p_BQ;
      weight += penetration;
    }
    if (weight <= 0) continue;
    p_BM /= weight;
    press.penetration[static_cast<int>(wall.face)] = deepest;
    const Vector3d f_B = -wall.n_B * (stiffness * deepest);
    press.force_B += f_B;
    press.torque_B += (p_BM - X_BS.translation()).cross(f_B);
  }
  return press;
}

ItemWallLoad::ItemWallLoad(double dt) : rate_(std::min(1.0, dt / 0.05)) {}

void ItemWallLoad::Update(int f, double load, bool first_step) {
  mean_[f] = first_step ? load : mean_[f] + rate_ * (load - mean_[f]);
}

void ItemWallLoad::SetBaseline() {
  baseline_ = mean_;
  baseline_set_ = true;
}

double ItemWallLoad::Bulge(int f, double pushing, double item_stiffness) const {
  const double extra = baseline_set_ ? std::max(0.0, mean_[f] - baseline_[f]) : 0.0;
  return std::min(extra, pushing) / item_stiffness;
}

}  // namespace stowsim::validator::internal
