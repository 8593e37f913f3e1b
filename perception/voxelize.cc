#include "perception/voxelize.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "perception/internal/p2_wall_field.h"

namespace stowsim::perception {
namespace {

/// A ray crossing of column (ix, iy) at height z; delta +1 entering, -1 leaving.
struct Crossing {
  int column;
  float z;
  int delta;
};

/// Edge function of s against the directed edge p -> q, computed from the
/// lexicographically smaller endpoint so that the shared edge of two triangles
/// gives exactly opposite values (a point on it is never counted twice or missed).
double EdgeFunction(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& s,
                    bool* top_left) {
  const bool swapped = q.x() < p.x() || (q.x() == p.x() && q.y() < p.y());
  const Eigen::Vector2d& a = swapped ? q : p;
  const Eigen::Vector2d& b = swapped ? p : q;
  const double e = (b.x() - a.x()) * (s.y() - a.y()) - (b.y() - a.y()) * (s.x() - a.x());
  // Top-left rule for a counter-clockwise triangle (y up): an edge owns its
  // points when it runs downward, or is horizontal and runs leftward.
  const Eigen::Vector2d d = q - p;
  *top_left = d.y() < 0 || (d.y() == 0 && d.x() < 0);
  return swapped ? -e : e;
}

int Clamp(int i) { return std::clamp(i, 0, kVoxels - 1); }

}  // namespace

void VoxelizeSolidInto(const TriangleMesh& solid, OccupancyGrid* grid) {
  grid->resize(kVoxelCount, 0);
  if (solid.triangles.empty()) return;
  const Eigen::Vector3d o = VoxelGridOrigin();
  const double k = kVoxelSize;
  std::vector<Crossing> crossings;
  crossings.reserve(solid.triangles.size() / 2 + 16);
  for (const Eigen::Vector3i& t : solid.triangles) {
    const Eigen::Vector3d& a3 = solid.vertices[t[0]];
    Eigen::Vector3d b3 = solid.vertices[t[1]];
    Eigen::Vector3d c3 = solid.vertices[t[2]];
    const double nz = (b3 - a3).x() * (c3 - a3).y() - (b3 - a3).y() * (c3 - a3).x();
    if (nz == 0) continue;  // vertical in projection: crosses no column
    // Normal up: the ray leaves the solid here.
    const int delta = nz > 0 ? -1 : 1;
    if (nz < 0) std::swap(b3, c3);  // counter-clockwise in projection
    const Eigen::Vector2d a = a3.head<2>(), b = b3.head<2>(), c = c3.head<2>();
    const double xmin = std::min({a.x(), b.x(), c.x()}), xmax = std::max({a.x(), b.x(), c.x()});
    const double ymin = std::min({a.y(), b.y(), c.y()}), ymax = std::max({a.y(), b.y(), c.y()});
    // Columns whose centre x = o.x + (ix + 0.5) k lies in [xmin, xmax].
    const int ix0 = std::max(0, static_cast<int>(std::ceil((xmin - o.x()) / k - 0.5)));
    const int ix1 = std::min(kVoxels - 1, static_cast<int>(std::floor((xmax - o.x()) / k - 0.5)));
    const int iy0 = std::max(0, static_cast<int>(std::ceil((ymin - o.y()) / k - 0.5)));
    const int iy1 = std::min(kVoxels - 1, static_cast<int>(std::floor((ymax - o.y()) / k - 0.5)));
    if (ix0 > ix1 || iy0 > iy1) continue;
    const double area = std::abs(nz);
    for (int ix = ix0; ix <= ix1; ++ix) {
      for (int iy = iy0; iy <= iy1; ++iy) {
        const Eigen::Vector2d s(o.x() + (ix + 0.5) * k, o.y() + (iy + 0.5) * k);
        bool tl0, tl1, tl2;
        const double e0 = EdgeFunction(b, c, s, &tl0);
        const double e1 = EdgeFunction(c, a, s, &tl1);
        const double e2 = EdgeFunction(a, b, s, &tl2);
        if (e0 < 0 || e1 < 0 || e2 < 0) continue;
        if ((e0 == 0 && !tl0) || (e1 == 0 && !tl1) || (e2 == 0 && !tl2)) continue;
        const double z = (e0 * a3.z() + e1 * b3.z() + e2 * c3.z()) / area;
        crossings.push_back({ix * kVoxels + iy, static_cast<float>(z), delta});
      }
    }
  }
  std::sort(crossings.begin(), crossings.end(), [](const Crossing& l, const Crossing& r) {
    return l.column != r.column ? l.column < r.column : l.z < r.z;
  });
  uint8_t* out = grid->data();
  for (size_t i = 0; i < crossings.size();) {
    const int column = crossings[i].column;
    int winding = 0;
    for (; i < crossings.size() && crossings[i].column == column; ++i) {
      winding += crossings[i].delta;
      if (winding == 0 || i + 1 >= crossings.size() || crossings[i + 1].column != column) continue;
      // Inside on (z_i, z_{i+1}): set the voxel centres there.
      const double z0 = crossings[i].z, z1 = crossings[i + 1].z;
      const int iz0 = std::max(0, static_cast<int>(std::ceil((z0 - o.z()) / k - 0.5)));
      const int iz1 =
          std::min(kVoxels - 1, static_cast<int>(std::ceil((z1 - o.z()) / k - 0.5)) - 1);
      for (int iz = iz0; iz <= iz1; ++iz) out[column * kVoxels + iz] = 1;
    }
  }
}

OccupancyGrid VoxelizeSolid(const TriangleMesh& solid) {
  OccupancyGrid grid(kVoxelCount, 0);
  VoxelizeSolidInto(solid, &grid);
  return grid;
}

void VoxelizeBeyondWallsInto(const std::array<TriangleMesh, kNumWallFaces>& walls,
                             OccupancyGrid* grid) {
  grid->resize(kVoxelCount, 0);
  const Eigen::Vector3d o = VoxelGridOrigin();
  const double k = kVoxelSize;
  for (const TriangleMesh& wall : walls) {
    const internal::WallField field(wall);
    if (field.empty()) continue;
    const int a = field.axis(), ua = field.u_axis(), va = field.v_axis();
    for (int iu = 0; iu < kVoxels; ++iu) {
      for (int iv = 0; iv < kVoxels; ++iv) {
        const double h = field.Height(o[ua] + (iu + 0.5) * k, o[va] + (iv + 0.5) * k);
        // Centre c = o[a] + (i + 0.5) k is beyond when outward * (c - h) > 0.
        const double f = (h - o[a]) / k - 0.5;
        int lo, hi;
        if (field.outward() > 0) {
          lo = static_cast<int>(std::floor(f)) + 1;
          hi = kVoxels - 1;
        } else {
          lo = 0;
          hi = static_cast<int>(std::ceil(f)) - 1;
        }
        lo = std::max(lo, 0);
        hi = std::min(hi, kVoxels - 1);
        for (int i = lo; i <= hi; ++i) {
          int idx[3];
          idx[a] = i;
          idx[ua] = iu;
          idx[va] = iv;
          (*grid)[VoxelIndex(idx[0], idx[1], idx[2])] = 1;
        }
      }
    }
  }
}

OccupancyGrid VoxelizeMeshes(const std::array<TriangleMesh, kNumWallFaces>& walls,
                             const TriangleMesh& lip, const std::vector<TriangleMesh>& objects,
                             bool objects_only) {
  OccupancyGrid grid(kVoxelCount, 0);
  if (!objects_only) {
    VoxelizeBeyondWallsInto(walls, &grid);
    VoxelizeSolidInto(lip, &grid);
  }
  for (const TriangleMesh& object : objects) VoxelizeSolidInto(object, &grid);
  return grid;
}

OccupancyGrid VoxelizeBlade(const BladeSpec& spec, const BladePlacement& placement) {
  OccupancyGrid grid(kVoxelCount, 0);
  Eigen::AlignedBox3d box;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d p_P((c & 1) ? placement.extension : 0.0,
                              ((c >> 1) & 1 ? 0.5 : -0.5) * spec.thickness,
                              ((c >> 2) & 1 ? 0.5 : -0.5) * spec.height);
    box.extend(placement.X_BP * p_P);
  }
  const Eigen::Vector3d o = VoxelGridOrigin();
  const Eigen::Vector3d lo_f = (box.min() - o) / kVoxelSize, hi_f = (box.max() - o) / kVoxelSize;
  if ((hi_f.array() < 0).any() || (lo_f.array() > kVoxels).any()) return grid;
  const Eigen::Vector3i lo(Clamp(static_cast<int>(std::floor(lo_f.x()))),
                           Clamp(static_cast<int>(std::floor(lo_f.y()))),
                           Clamp(static_cast<int>(std::floor(lo_f.z()))));
  const Eigen::Vector3i hi(Clamp(static_cast<int>(std::floor(hi_f.x()))),
                           Clamp(static_cast<int>(std::floor(hi_f.y()))),
                           Clamp(static_cast<int>(std::floor(hi_f.z()))));
  for (int ix = lo.x(); ix <= hi.x(); ++ix) {
    for (int iy = lo.y(); iy <= hi.y(); ++iy) {
      for (int iz = lo.z(); iz <= hi.z(); ++iz) {
        if (PlateIntersectsBox(spec, placement, VoxelLower(ix, iy, iz), VoxelUpper(ix, iy, iz))) {
          grid[VoxelIndex(ix, iy, iz)] = 1;
        }
      }
    }
  }
  return grid;
}

VoxelTensor BuildTensor(const OccupancyGrid& occupy, const OccupancyGrid& object,
                        const OccupancyGrid& blade, bool mask_occupy, bool mask_object,
                        bool mask_blade) {
  VoxelTensor tensor;
  tensor.data.assign(static_cast<size_t>(kTensorChannels) * kVoxelCount, 0.0f);
  const OccupancyGrid* grids[3] = {&occupy, &object, &blade};
  const bool masked[3] = {mask_occupy, mask_object, mask_blade};
  const char* names[3] = {"occupy", "object", "blade"};
  for (int c = 0; c < 3; ++c) {
    float* channel = tensor.data.data() + static_cast<size_t>(c) * kVoxelCount;
    float* mask = tensor.data.data() + static_cast<size_t>(c + 3) * kVoxelCount;
    if (masked[c]) {
      std::fill(mask, mask + kVoxelCount, 1.0f);
      continue;
    }
    if (grids[c]->size() != static_cast<size_t>(kVoxelCount)) {
      throw std::invalid_argument(std::string("BuildTensor: ") + names[c] + " grid has " +
                                  std::to_string(grids[c]->size()) + " values, must have " +
                                  std::to_string(kVoxelCount));
    }
    const uint8_t* src = grids[c]->data();
    for (int i = 0; i < kVoxelCount; ++i) channel[i] = src[i] ? 1.0f : 0.0f;
  }
  return tensor;
}

OccupancyGrid PodInteriorRegion(const PodGeometry& pod) {
  OccupancyGrid region(kVoxelCount, 0);
  for (int ix = 0; ix < kVoxels; ++ix) {
    for (int iy = 0; iy < kVoxels; ++iy) {
      for (int iz = 0; iz < kVoxels; ++iz) {
        const Eigen::Vector3d c = VoxelCenter(ix, iy, iz);
        region[VoxelIndex(ix, iy, iz)] = c.x() >= 0 && c.x() <= pod.depth &&
                                         std::abs(c.y()) <= pod.width / 2 && c.z() >= 0 &&
                                         c.z() <= pod.height;
      }
    }
  }
  return region;
}

double OccupancyIoU(const OccupancyGrid& a, const OccupancyGrid& b, const OccupancyGrid& region) {
  int inter = 0, uni = 0;
  for (int i = 0; i < kVoxelCount; ++i) {
    if (!region[i]) continue;
    inter += a[i] && b[i];
    uni += a[i] || b[i];
  }
  return uni == 0 ? 1.0 : static_cast<double>(inter) / uni;
}

}  // namespace stowsim::perception
