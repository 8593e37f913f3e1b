#include "validator/dbscan.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace stowsim::validator {
namespace {

struct CellKey {
  int64_t x, y, z;
  bool operator==(const CellKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct CellHash {
  size_t operator()(const CellKey& k) const {
    return static_cast<size_t>(k.x * 73856093LL ^ k.y * 19349663LL ^ k.z * 83492791LL);
  }
};

}  // namespace

std::vector<int> Dbscan(const std::vector<Eigen::Vector3d>& points, double eps, int min_points) {
  const int n = static_cast<int>(points.size());
  // The neighbourhood radius, which is also the grid's cell size (so the 27
  // cells around a point hold all its neighbours).
  const double radius = eps + kDbscanSlack;
  const auto cell_of = [radius](const Eigen::Vector3d& p) {
    return CellKey{static_cast<int64_t>(std::floor(p.x() / radius)),
                   static_cast<int64_t>(std::floor(p.y() / radius)),
                   static_cast<int64_t>(std::floor(p.z() / radius))};
  };
  std::unordered_map<CellKey, std::vector<int>, CellHash> grid;
  for (int i = 0; i < n; ++i) grid[cell_of(points[i])].push_back(i);
  const double eps2 = radius * radius;
  const auto gather = [&](int i, std::vector<int>* out) {
    out->clear();
    const CellKey c = cell_of(points[i]);
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        for (int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find({c.x + dx, c.y + dy, c.z + dz});
          if (it == grid.end()) continue;
          for (int j : it->second) {
            if ((points[j] - points[i]).squaredNorm() <= eps2) out->push_back(j);
          }
        }
      }
    }
  };
  // A cluster is every point density-reachable from its first core point that
  // no earlier cluster holds, whatever order it is expanded in, so neighbours
  // need no sorting and each point is claimed (and expanded) at most once.
  constexpr int kUnvisited = -2, kNoise = -1;
  std::vector<int> label(n, kUnvisited);
  std::vector<int> near, frontier;
  int cluster = 0;
  const auto claim = [&]() {
    for (int j : near) {
      if (label[j] == kNoise) {
        label[j] = cluster;  // border point
      } else if (label[j] == kUnvisited) {
        label[j] = cluster;
        frontier.push_back(j);
      }
    }
  };
  for (int i = 0; i < n; ++i) {
    if (label[i] != kUnvisited) continue;
    gather(i, &near);
    if (static_cast<int>(near.size()) < min_points) {
      label[i] = kNoise;
      continue;
    }
    label[i] = cluster;
    frontier.clear();
    claim();
    while (!frontier.empty()) {
      const int j = frontier.back();
      frontier.pop_back();
      gather(j, &near);
      if (static_cast<int>(near.size()) >= min_points) claim();
    }
    ++cluster;
  }
  return label;
}

int CountClusters(const std::vector<int>& labels) {
  int m = -1;
  for (int l : labels) m = std::max(m, l);
  return m + 1;
}

}  // namespace stowsim::validator
