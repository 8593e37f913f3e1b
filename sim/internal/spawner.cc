#include "sim/internal/spawner.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/internal/item_library.h"

namespace stowsim::sim::internal {
namespace {

constexpr double kCell = 0.005;  // height-map resolution (m)
constexpr double kWallClearance = 0.004;
constexpr double kItemClearance = 0.003;
constexpr double kTopClearance = 0.015;
constexpr double kFrontClearance = 0.02;  // stowing leaves items behind the opening
constexpr double kDropGap = 0.002;        // items start this far above their support

class HeightMap {
 public:
  HeightMap(double depth, double width)
      : nx_(static_cast<int>(std::ceil(depth / kCell))),
        ny_(static_cast<int>(std::ceil(width / kCell))),
        y0_(-width / 2),
        h_(static_cast<size_t>(nx_) * ny_, 0.0) {}

  /// Highest value over the footprint [x0, x1] x [y0, y1].
  double Max(double x0, double x1, double y0, double y1) const {
    double m = 0;
    const int i0 = std::max(0, static_cast<int>(std::floor(x0 / kCell)));
    const int i1 = std::min(nx_ - 1, static_cast<int>(std::floor(x1 / kCell)));
    const int j0 = std::max(0, static_cast<int>(std::floor((y0 - y0_) / kCell)));
    const int j1 = std::min(ny_ - 1, static_cast<int>(std::floor((y1 - y0_) / kCell)));
    for (int i = i0; i <= i1; ++i) {
      for (int j = j0; j <= j1; ++j) m = std::max(m, h_[static_cast<size_t>(i) * ny_ + j]);
    }
    return m;
  }
  void Raise(double x0, double x1, double y0, double y1, double z) {
    const int i0 = std::max(0, static_cast<int>(std::floor(x0 / kCell)));
    const int i1 = std::min(nx_ - 1, static_cast<int>(std::floor(x1 / kCell)));
    const int j0 = std::max(0, static_cast<int>(std::floor((y0 - y0_) / kCell)));
    const int j1 = std::min(ny_ - 1, static_cast<int>(std::floor((y1 - y0_) / kCell)));
    for (int i = i0; i <= i1; ++i) {
      for (int j = j0; j <= j1; ++j) {
        double& c = h_[static_cast<size_t>(i) * ny_ + j];
        c = std::max(c, z);
      }
    }
  }

 private:
  int nx_, ny_;
  double y0_;
  std::vector<double> h_;
};

const ItemFamily& PickFamily(const std::vector<ItemFamily>& families, Rng& rng) {
  double total = 0;
  for (const auto& f : families) total += f.weight;
  double r = rng.Uniform() * total;
  for (const auto& f : families) {
    if (r < f.weight) return f;
    r -= f.weight;
  }
  return families.back();
}

Eigen::Matrix3d SpawnRotation(const ItemFamily& family, Rng& rng) {
  bool lying = family.orientation == Orientation::kLying;
  if (family.orientation == Orientation::kAny) lying = rng.Bernoulli(0.5);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (lying) {
    // Tip over onto a side: about x or about y, either way up.
    const Eigen::Vector3d axis =
        rng.Bernoulli(0.5) ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    R = Eigen::AngleAxisd(rng.Bernoulli(0.5) ? M_PI / 2 : -M_PI / 2, axis).toRotationMatrix();
  }
  double yaw = rng.Uniform(-family.yaw_deg, family.yaw_deg) * M_PI / 180.0;
  if (family.quarter_turns && rng.Bernoulli(0.5)) yaw += M_PI / 2;
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R;
}

}  // namespace

std::vector<SceneItem> SpawnItems(const SceneConfig& config, const PodGeometry& pod,
                                  const std::array<BulgeField, kNumWallFaces>& bulges, Rng& rng) {
  const int target = static_cast<int>(rng.UniformInt(config.count.first, config.count.second));
  const bool dense = config.packing == "dense";
  HeightMap heights(pod.depth, pod.width);
  std::vector<SceneItem> items;
  const auto draw = [&]() {
    const ItemFamily& family = PickFamily(config.families, rng);
    const UnitMesh& unit = GetUnitMesh(family.mesh_path);
    SceneItem item;
    item.family = family.name;
    item.mesh_path = family.mesh_path;
    item.scale = Eigen::Vector3d(rng.Uniform(family.size_x.first, family.size_x.second),
                                 rng.Uniform(family.size_y.first, family.size_y.second),
                                 rng.Uniform(family.size_z.first, family.size_z.second));
    item.mass = rng.Uniform(family.mass.first, family.mass.second);
    item.friction = rng.Uniform(family.friction.first, family.friction.second);
    item.color = Eigen::Vector3f(static_cast<float>(rng.Uniform(0.15, 0.95)),
                                 static_cast<float>(rng.Uniform(0.15, 0.95)),
                                 static_cast<float>(rng.Uniform(0.15, 0.95)));
    item.mesh_I = unit.mesh.Scaled(item.scale);
    item.volume = unit.volume * item.scale.prod();
    item.X_BI = Eigen::Isometry3d::Identity();
    item.X_BI.linear() = SpawnRotation(family, rng);
    return item;
  };
  // Dense packing draws a pool of twice the target and places the largest
  // first (first-fit decreasing); random packing places items as drawn.
  std::vector<SceneItem> pool;
  if (dense) {
    for (int k = 0; k < 2 * target; ++k) pool.push_back(draw());
    std::stable_sort(pool.begin(), pool.end(),
                     [](const SceneItem& a, const SceneItem& b) { return a.volume > b.volume; });
  }
  size_t next = 0;
  int failures = 0;
  const int max_failures = dense ? static_cast<int>(pool.size()) : 4;
  while (static_cast<int>(items.size()) < target && failures < max_failures) {
    if (dense && next >= pool.size()) break;
    SceneItem item = dense ? std::move(pool[next++]) : draw();
    const Eigen::Matrix3d R = item.X_BI.linear();

    // Bounds of the rotated item about its own origin.
    Eigen::AlignedBox3d box;
    for (const auto& v : item.mesh_I.vertices) box.extend(R * v);
    const Eigen::Vector3d lo = box.min() - Eigen::Vector3d(kItemClearance, kItemClearance, 0);
    const Eigen::Vector3d hi = box.max() + Eigen::Vector3d(kItemClearance, kItemClearance, 0);

    // Candidate origins (x, y) whose footprint lies inside the nominal walls.
    // Slender items standing near the opening would topple out over the lip.
    const double item_height = hi.z() - lo.z();
    const bool slender = (hi.x() - lo.x()) < 0.6 * item_height;
    const double front =
        slender ? std::max(kFrontClearance, 0.45 * item_height - pod.lip_height) : kFrontClearance;
    const double x_min = front - lo.x(), x_max = pod.depth - kWallClearance - hi.x();
    const double y_min = -pod.width / 2 + kWallClearance - lo.y();
    const double y_max = pod.width / 2 - kWallClearance - hi.y();
    if (x_min > x_max || y_min > y_max) {
      ++failures;
      continue;
    }
    std::vector<Eigen::Vector2d> candidates;
    if (dense) {
      for (double x = x_max; x >= x_min - 1e-12; x -= kCell) {
        for (double y = y_min; y <= y_max + 1e-12; y += kCell) candidates.emplace_back(x, y);
        candidates.emplace_back(x, y_max);
      }
    } else {
      for (int k = 0; k < 24; ++k) {
        candidates.emplace_back(rng.Uniform(x_min, x_max), rng.Uniform(y_min, y_max));
      }
    }
    double best_score = std::numeric_limits<double>::infinity();
    Eigen::Vector3d best_origin = Eigen::Vector3d::Zero();
    for (const Eigen::Vector2d& c : candidates) {
      const double fx0 = c.x() + lo.x(), fx1 = c.x() + hi.x();
      const double fy0 = c.y() + lo.y(), fy1 = c.y() + hi.y();
      const double base = heights.Max(fx0, fx1, fy0, fy1) + kDropGap;
      const double top = base + (hi.z() - lo.z());
      if (top > pod.height - kTopClearance) continue;
      // Inward bulges of the fabric walls narrow the space they hang over.
      const double v0 = base / pod.height, v1 = top / pod.height;
      const double u0 = fx0 / pod.depth, u1 = fx1 / pod.depth;
      const auto bulge = [&](WallFace f, double a0, double a1, double b0, double b1) {
        return bulges[static_cast<int>(f)].MaxIntrusion(a0, a1, b0, b1) + kWallClearance;
      };
      if (fy1 > pod.width / 2 - bulge(WallFace::kLeft, u0, u1, v0, v1)) continue;
      if (fy0 < -pod.width / 2 + bulge(WallFace::kRight, u0, u1, v0, v1)) continue;
      const double w0 = (fy0 + pod.width / 2) / pod.width, w1 = (fy1 + pod.width / 2) / pod.width;
      if (fx1 > pod.depth - bulge(WallFace::kBack, w0, w1, v0, v1)) continue;
      if (top > pod.height - bulge(WallFace::kTop, u0, u1, w0, w1)) continue;
      // Lowest first; dense packing then prefers the back and the sides.
      double score = base;
      if (dense) score += 1e-3 * (pod.depth - c.x()) + 1e-4 * (pod.width / 2 - std::abs(c.y()));
      if (score < best_score) {
        best_score = score;
        best_origin = Eigen::Vector3d(c.x(), c.y(), base - lo.z());
      }
    }
    if (!std::isfinite(best_score)) {
      ++failures;
      continue;
    }
    item.X_BI.translation() = best_origin;
    heights.Raise(best_origin.x() + lo.x(), best_origin.x() + hi.x(), best_origin.y() + lo.y(),
                  best_origin.y() + hi.y(), best_origin.z() + hi.z());
    items.push_back(std::move(item));
  }
  return items;
}

}  // namespace stowsim::sim::internal
