#include "model/pose_extraction.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>

#include "model/internal/math.h"

namespace stowsim::model {
namespace {

using internal::kPi;

/// The rolled plate's cross-section in the y-z plane of B: a t x h rectangle
/// centred at (cy, cz) with unit axes u (thickness) and w (height).
struct Section {
  double cy, cz, uy, uz, wy, wz, half_t, half_h;
};

Section SectionOf(const BladeSpec& spec, const BladePlacement& p) {
  const Eigen::Matrix3d R = p.X_BP.linear();
  const Eigen::Vector3d t = p.X_BP.translation();
  return {
      t.y(), t.z(), R(1, 1), R(2, 1), R(1, 2), R(2, 2), 0.5 * spec.thickness, 0.5 * spec.height};
}

/// Calls f(iy, iz) for every grid cell whose y-z square meets the section
/// (2-D separating-axis test, touching counts as meeting like PlateIntersectsBox).
template <typename F>
void ForSectionCells(const Section& s, F f) {
  const double hs = 0.5 * kVoxelSize;
  const double ry = std::abs(s.uy) * s.half_t + std::abs(s.wy) * s.half_h;
  const double rz = std::abs(s.uz) * s.half_t + std::abs(s.wz) * s.half_h;
  const Eigen::Vector3d o = VoxelGridOrigin();
  const int y_lo = std::max(0, static_cast<int>(std::floor((s.cy - ry - o.y()) / kVoxelSize)));
  const int y_hi =
      std::min(kVoxels - 1, static_cast<int>(std::floor((s.cy + ry - o.y()) / kVoxelSize)));
  const int z_lo = std::max(0, static_cast<int>(std::floor((s.cz - rz - o.z()) / kVoxelSize)));
  const int z_hi =
      std::min(kVoxels - 1, static_cast<int>(std::floor((s.cz + rz - o.z()) / kVoxelSize)));
  constexpr double kEps = 1e-12;
  for (int iy = y_lo; iy <= y_hi; ++iy) {
    const double dy = o.y() + (iy + 0.5) * kVoxelSize - s.cy;
    if (std::abs(dy) > hs + ry + kEps) continue;
    for (int iz = z_lo; iz <= z_hi; ++iz) {
      const double dz = o.z() + (iz + 0.5) * kVoxelSize - s.cz;
      if (std::abs(dz) > hs + rz + kEps) continue;
      if (std::abs(dy * s.uy + dz * s.uz) >
          s.half_t + hs * (std::abs(s.uy) + std::abs(s.uz)) + kEps)
        continue;
      if (std::abs(dy * s.wy + dz * s.wz) >
          s.half_h + hs * (std::abs(s.wy) + std::abs(s.wz)) + kEps)
        continue;
      f(iy, iz);
    }
  }
}

/// The voxel layers [lo, hi] along x that the plate's x range meets (lo > hi: none).
std::pair<int, int> XRange(const BladePlacement& p) {
  const double x0 = p.X_BP.translation().x();
  const double x1 = x0 + p.extension;
  const int lo = std::max(0, static_cast<int>(std::ceil(x0 / kVoxelSize)) - 1);
  const int hi = std::min(kVoxels - 1, static_cast<int>(std::floor(x1 / kVoxelSize)));
  // Voxel ix spans [ix h, (ix + 1) h]; it meets [x0, x1] iff ix h <= x1 and (ix + 1) h >= x0.
  int a = lo;
  while (a <= hi && (a + 1) * kVoxelSize < x0) ++a;
  return {a, hi};
}

/// Column prefix sums of Ô along x: sum over ix in [a, b] of column (iy, iz).
class ColumnSums {
 public:
  explicit ColumnSums(const std::vector<float>& o) : prefix_(kVoxels * kVoxels * (kVoxels + 1)) {
    for (int iy = 0; iy < kVoxels; ++iy) {
      for (int iz = 0; iz < kVoxels; ++iz) {
        double* p = &prefix_[(iy * kVoxels + iz) * (kVoxels + 1)];
        p[0] = 0;
        for (int ix = 0; ix < kVoxels; ++ix) p[ix + 1] = p[ix] + o[VoxelIndex(ix, iy, iz)];
      }
    }
  }
  double Sum(int iy, int iz, int a, int b) const {
    if (a > b) return 0;
    const double* p = &prefix_[(iy * kVoxels + iz) * (kVoxels + 1)];
    return p[b + 1] - p[a];
  }

 private:
  std::vector<double> prefix_;
};

double Score(const BladeSpec& spec, const BladePlacement& p, const ColumnSums& sums) {
  // Named, not a structured binding: C++17 lambdas cannot capture one (clang refuses).
  const std::pair<int, int> x = XRange(p);
  double s = 0;
  ForSectionCells(SectionOf(spec, p),
                  [&](int iy, int iz) { s += sums.Sum(iy, iz, x.first, x.second); });
  return s;
}

/// The deepest x layer holding at least kTipLayerFraction of the median
/// cross-section of the component's occupied layers (see the header).
int DeepestFullLayer(const std::array<int, kVoxels>& layer) {
  std::vector<int> occupied;
  for (int n : layer)
    if (n > 0) occupied.push_back(n);
  std::nth_element(occupied.begin(), occupied.begin() + occupied.size() / 2, occupied.end());
  const double need = kTipLayerFraction * occupied[occupied.size() / 2];
  for (int ix = kVoxels - 1; ix >= 0; --ix) {
    if (layer[ix] >= need) return ix;  // need > 0: empty layers never qualify
  }
  return 0;  // unreachable: the median layer itself qualifies
}

bool Better(const ScoredPlacement& a, const ScoredPlacement& b) {
  // Ties keep generation order (stable sort), so results are deterministic.
  return a.score > b.score;
}

}  // namespace

int LabelComponents(const std::vector<float>& occupancy, double threshold,
                    std::vector<int>* labels) {
  labels->assign(kVoxelCount, -1);
  int n = 0;
  std::vector<int> stack;
  for (int v = 0; v < kVoxelCount; ++v) {
    if (occupancy[v] < threshold || (*labels)[v] >= 0) continue;
    (*labels)[v] = n;
    stack.push_back(v);
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      const int ux = u / (kVoxels * kVoxels), uy = (u / kVoxels) % kVoxels, uz = u % kVoxels;
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = ux + dx;
        if (x < 0 || x >= kVoxels) continue;
        for (int dy = -1; dy <= 1; ++dy) {
          const int y = uy + dy;
          if (y < 0 || y >= kVoxels) continue;
          for (int dz = -1; dz <= 1; ++dz) {
            const int z = uz + dz;
            if (z < 0 || z >= kVoxels) continue;
            const int w = VoxelIndex(x, y, z);
            if ((*labels)[w] >= 0 || occupancy[w] < threshold) continue;
            (*labels)[w] = n;
            stack.push_back(w);
          }
        }
      }
    }
    ++n;
  }
  return n;
}

std::vector<int> StraightPlateFootprint(const BladeSpec& spec, const BladePlacement& placement) {
  assert((placement.X_BP.linear().col(0) - Eigen::Vector3d::UnitX()).norm() < 1e-9);
  std::vector<int> out;
  const std::pair<int, int> x = XRange(placement);
  ForSectionCells(SectionOf(spec, placement), [&](int iy, int iz) {
    for (int ix = x.first; ix <= x.second; ++ix) out.push_back(VoxelIndex(ix, iy, iz));
  });
  std::sort(out.begin(), out.end());
  return out;
}

ExtractedPoses ExtractPoses(const std::vector<float>& occupancy, const BladeSpec& spec,
                            const ExtractionOptions& options) {
  if (occupancy.size() != static_cast<size_t>(kVoxelCount)) {
    throw std::invalid_argument("ExtractPoses: occupancy holds " +
                                std::to_string(occupancy.size()) + " values, must hold 32^3");
  }
  if (options.rolls < 2 || options.rolls % 2 != 0 || options.k < 0 || options.candidates < 0 ||
      !(options.threshold > 0 && options.threshold <= 1)) {
    throw std::invalid_argument(
        "ExtractPoses: need an even rolls >= 2, k >= 0, candidates >= 0, "
        "threshold in (0, 1]");
  }
  ExtractedPoses out;
  double threshold = options.threshold;
  const float max_o = *std::max_element(occupancy.begin(), occupancy.end());
  if (max_o < threshold) threshold = 0.5 * max_o;
  if (!(max_o > 0)) return out;

  std::vector<int> labels;
  out.components = LabelComponents(occupancy, threshold, &labels);
  const int n = out.components;
  std::vector<double> sum_y(n, 0), sum_z(n, 0);
  std::vector<int> count(n, 0);
  std::vector<std::array<int, kVoxels>> layer(n);  // "on" voxels per x layer
  for (auto& l : layer) l.fill(0);
  std::vector<std::set<std::pair<int, int>>> columns(n);
  for (int v = 0; v < kVoxelCount; ++v) {
    const int c = labels[v];
    if (c < 0) continue;
    const int ix = v / (kVoxels * kVoxels), iy = (v / kVoxels) % kVoxels, iz = v % kVoxels;
    const Eigen::Vector3d p = VoxelCenter(ix, iy, iz);
    sum_y[c] += p.y();
    sum_z[c] += p.z();
    ++count[c];
    ++layer[c][ix];
    columns[c].insert({iy, iz});
  }
  std::vector<int> x_max(n, 0);
  for (int c = 0; c < n; ++c) x_max[c] = DeepestFullLayer(layer[c]);

  const ColumnSums sums(occupancy);
  const int distinct = options.rolls / 2;
  const double step = 2 * kPi / options.rolls;
  std::vector<ScoredPlacement> primary;
  for (int c = 0; c < n; ++c) {
    const double b = (x_max[c] + 0.5) * kVoxelSize - kRootX;
    for (int r = 0; r < distinct; ++r) {
      ScoredPlacement s;
      s.roll = r * step;
      s.component = c;
      s.placement = StraightPlacement(kRootX, sum_y[c] / count[c], sum_z[c] / count[c], s.roll, b);
      s.score = Score(spec, s.placement, sums);
      primary.push_back(s);
    }
  }
  std::stable_sort(primary.begin(), primary.end(), Better);

  std::vector<ScoredPlacement> extra;
  if (static_cast<int>(primary.size()) < std::max(options.k, options.candidates)) {
    for (int c = 0; c < n; ++c) {
      const double b = (x_max[c] + 0.5) * kVoxelSize - kRootX;
      for (const auto& [iy, iz] : columns[c]) {
        const Eigen::Vector3d centre = VoxelCenter(0, iy, iz);
        for (int r = 0; r < distinct; ++r) {
          ScoredPlacement s;
          s.roll = r * step;
          s.component = c;
          s.placement = StraightPlacement(kRootX, centre.y(), centre.z(), s.roll, b);
          s.score = Score(spec, s.placement, sums);
          extra.push_back(s);
        }
      }
    }
    std::stable_sort(extra.begin(), extra.end(), Better);
  }
  auto fill = [&](std::vector<ScoredPlacement>* dst, size_t want) {
    for (const auto* list : {&primary, &extra}) {
      for (const ScoredPlacement& s : *list) {
        if (dst->size() >= want) return;
        dst->push_back(s);
      }
    }
  };
  fill(&out.top_k, static_cast<size_t>(options.k));
  fill(&out.candidates, static_cast<size_t>(options.candidates));
  return out;
}

}  // namespace stowsim::model
