#include "perception/tsdf.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "perception/internal/p2_wall_field.h"

namespace stowsim::perception {
namespace {

constexpr float kNoHeight = -std::numeric_limits<float>::infinity();

/// An object's back-projected points (B) and their bounds.
struct ObjectPoints {
  std::vector<Eigen::Vector3f> p_B;
  Eigen::AlignedBox3d bounds;
};

/// Per-grid index limits along one axis, from the walls bounding that axis:
/// sample idx[axis] is inside iff lo[t] <= idx[axis] <= hi[t], t indexing the
/// two other axes (u, v) = ((axis + 1) % 3, (axis + 2) % 3) as t = iu * n[v] + iv.
struct AxisLimits {
  std::vector<int> lo, hi;
};

}  // namespace

struct ObjectFusion::Impl {
  TsdfOptions options;
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Eigen::Isometry3d X_CB;
  std::vector<float> depth;  ///< row-major, 0 = no return
  std::vector<uint8_t> ids;  ///< row-major instance ids
  std::vector<uint8_t> front;  ///< 1 where the surface normal is near horizontal
  std::array<int, 256> up_points{};
  internal::WallFields walls;
  Eigen::AlignedBox3d bin;  ///< bounds of the wall surfaces
  std::vector<int> object_ids;
  std::array<ObjectPoints, 256> objects;

  AxisLimits Limits(int axis, const ScalarGrid& grid) const;
};

ObjectFusion::ObjectFusion(const Observation& observation, const PointCloud& cloud,
                           const std::array<TriangleMesh, kNumWallFaces>& walls,
                           const TsdfOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = options;
  const CameraIntrinsics& k = observation.intrinsics;
  m.width = observation.depth.cols;
  m.height = observation.depth.rows;
  m.fx = k.fx;
  m.fy = k.fy;
  m.cx = k.cx;
  m.cy = k.cy;
  m.X_CB = observation.X_BC.inverse();
  m.walls = internal::MakeWallFields(walls);
  for (const TriangleMesh& w : walls) m.bin.extend(w.Bounds());

  const int n = m.width * m.height;
  m.depth.resize(n);
  m.ids.resize(n);
  std::vector<int> holes;
  for (int v = 0; v < m.height; ++v) {
    const float* d = observation.depth.ptr<float>(v);
    const uint8_t* id = observation.mask.ptr<uint8_t>(v);
    for (int u = 0; u < m.width; ++u) {
      const int i = v * m.width + u;
      const bool valid = std::isfinite(d[u]) && d[u] > 0;
      m.depth[i] = valid ? d[u] : 0.0f;
      m.ids[i] = id[u];
      if (!valid && id[u] != kMaskBackground) holes.push_back(i);
    }
  }
  // Fill dropouts from valid same-id neighbours (Jacobi passes over the holes).
  std::vector<float> filled;
  for (int pass = 0; pass < options.fill_passes && !holes.empty(); ++pass) {
    filled.assign(holes.size(), 0.0f);
    for (size_t h = 0; h < holes.size(); ++h) {
      const int i = holes[h], u = i % m.width, v = i / m.width;
      float sum = 0;
      int count = 0;
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= m.width || vv >= m.height) continue;
          const int j = vv * m.width + uu;
          if (m.ids[j] == m.ids[i] && m.depth[j] > 0) {
            sum += m.depth[j];
            ++count;
          }
        }
      }
      if (count > 0) filled[h] = sum / count;
    }
    size_t keep = 0;
    for (size_t h = 0; h < holes.size(); ++h) {
      if (filled[h] > 0) {
        m.depth[holes[h]] = filled[h];
      } else {
        holes[keep++] = holes[h];
      }
    }
    holes.resize(keep);
  }

  // Object points, from the back-projected cloud.
  std::array<int, 256> counts{};
  for (size_t i = 0; i < cloud.size(); ++i) ++counts[cloud.id[i]];
  for (int id = kFirstItemId; id < 256; ++id) {
    if (counts[id] >= std::max(1, options.min_object_pixels)) {
      m.object_ids.push_back(id);
      m.objects[id].p_B.reserve(counts[id]);
    }
  }
  m.front.assign(n, 0);
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& nb = cloud.n_B[i];
    if (nb.squaredNorm() > 0.5 && std::abs(nb.z()) < 0.5) m.front[cloud.pixel[i]] = 1;
    if (nb.z() > 0.7) ++m.up_points[cloud.id[i]];
  }
  for (size_t i = 0; i < cloud.size(); ++i) {
    const int id = cloud.id[i];
    if (id < kFirstItemId || counts[id] < std::max(1, options.min_object_pixels)) continue;
    m.objects[id].p_B.push_back(cloud.p_B[i].cast<float>());
    m.objects[id].bounds.extend(cloud.p_B[i]);
  }
}

ObjectFusion::~ObjectFusion() = default;

const std::vector<int>& ObjectFusion::object_ids() const { return impl_->object_ids; }

AxisLimits ObjectFusion::Impl::Limits(int axis, const ScalarGrid& grid) const {
  const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
  const int nu = grid.size[ua], nv = grid.size[va];
  AxisLimits limits;
  limits.lo.assign(static_cast<size_t>(nu) * nv, 0);
  limits.hi.assign(static_cast<size_t>(nu) * nv, grid.size[axis] - 1);
  for (const internal::WallField& wall : walls) {
    if (wall.empty() || wall.axis() != axis) continue;
    for (int iu = 0; iu < nu; ++iu) {
      for (int iv = 0; iv < nv; ++iv) {
        const double h = wall.Height(grid.origin[ua] + iu * grid.spacing,
                                     grid.origin[va] + iv * grid.spacing);
        const double f = (h - grid.origin[axis]) / grid.spacing;
        const int t = iu * nv + iv;
        if (wall.outward() > 0) {
          limits.hi[t] = std::min(limits.hi[t], static_cast<int>(std::floor(f)));
        } else {
          limits.lo[t] = std::max(limits.lo[t], static_cast<int>(std::ceil(f)));
        }
      }
    }
  }
  return limits;
}

ScalarGrid ObjectFusion::Fuse(int id) const {
  const Impl& m = *impl_;
  const TsdfOptions& o = m.options;
  ScalarGrid grid;
  if (id < 0 || id > 255 || m.objects[id].p_B.empty()) return grid;
  const ObjectPoints& object = m.objects[id];

  // The local grid: the points' bounds plus a margin, down to the floor, inside the bin.
  const double h = o.voxel;
  const double margin = o.truncation + 2 * h;
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(h);
  Eigen::Vector3d lo = object.bounds.min() - Eigen::Vector3d::Constant(margin);
  Eigen::Vector3d hi = object.bounds.max() + Eigen::Vector3d::Constant(margin);
  lo.z() = m.bin.min().z() - h;
  lo = lo.cwiseMax(m.bin.min() - pad);
  hi = hi.cwiseMin(m.bin.max() + pad);
  if ((hi.array() <= lo.array()).any()) return grid;
  const Eigen::Vector3i n = ((hi - lo) / h).array().ceil().cast<int>() + 1;
  grid.Reset(lo, h, n, 1.0f);
  const int nx = n.x(), ny = n.y(), nz = n.z();

  // The footprint seen from above: the convex hull of the columns holding
  // points; each column's top is its highest point, spread into empty hull
  // columns from their neighbours.
  std::vector<float> top(static_cast<size_t>(nx) * ny, kNoHeight);
  for (const Eigen::Vector3f& p : object.p_B) {
    const int ix = static_cast<int>(std::lround((p.x() - lo.x()) / h));
    const int iy = static_cast<int>(std::lround((p.y() - lo.y()) / h));
    if (ix < 0 || iy < 0 || ix >= nx || iy >= ny) continue;
    float& t = top[ix * ny + iy];
    t = std::max(t, p.z());
  }
  {
    std::vector<cv::Point> cells;
    for (int ix = 0; ix < nx; ++ix) {
      for (int iy = 0; iy < ny; ++iy) {
        if (top[ix * ny + iy] != kNoHeight) cells.emplace_back(iy, ix);
      }
    }
    cv::Mat hull_mask(nx, ny, CV_8U, cv::Scalar(0));
    std::vector<cv::Point> hull;
    cv::convexHull(cells, hull);
    cv::fillConvexPoly(hull_mask, hull, cv::Scalar(1));
    for (int pass = 0; pass < nx + ny; ++pass) {
      bool missing = false;
      std::vector<float> next = top;
      for (int ix = 0; ix < nx; ++ix) {
        const uint8_t* in_hull = hull_mask.ptr<uint8_t>(ix);
        for (int iy = 0; iy < ny; ++iy) {
          if (!in_hull[iy] || top[ix * ny + iy] != kNoHeight) continue;
          float best = kNoHeight;
          for (int dx = -1; dx <= 1; ++dx) {
            for (int dy = -1; dy <= 1; ++dy) {
              const int jx = ix + dx, jy = iy + dy;
              if (jx >= 0 && jy >= 0 && jx < nx && jy < ny) best = std::max(best, top[jx * ny + jy]);
            }
          }
          next[ix * ny + iy] = best;
          missing |= best == kNoHeight;
        }
      }
      top.swap(next);
      if (!missing) break;
    }
  }

  const AxisLimits lx = m.Limits(0, grid), ly = m.Limits(1, grid), lz = m.Limits(2, grid);

  // p_C of sample (ix, iy, iz) = c0 + ix dx + iy dy + iz dz.
  const Eigen::Matrix3d R = m.X_CB.linear();
  const Eigen::Vector3f c0 = (m.X_CB * lo).cast<float>();
  const Eigen::Vector3f dx = (h * R.col(0)).cast<float>();
  const Eigen::Vector3f dy = (h * R.col(1)).cast<float>();
  const Eigen::Vector3f dz = (h * R.col(2)).cast<float>();
  const float fx = static_cast<float>(m.fx), fy = static_cast<float>(m.fy);
  const float cx = static_cast<float>(m.cx) + 0.5f, cy = static_cast<float>(m.cy) + 0.5f;
  const float inv_trunc = static_cast<float>(1.0 / o.truncation);
  const float max_extent = static_cast<float>(o.max_depth_extent);
  const float w = static_cast<float>(m.width), hgt = static_cast<float>(m.height);
  const uint8_t self = static_cast<uint8_t>(id);

  static const float exp_ray = getenv("EXP_RAY") ? atof(getenv("EXP_RAY")) : 0;
  static const float exp_front = getenv("EXP_FRONT") ? atof(getenv("EXP_FRONT")) : 0;
  static const float exp_upfrac = getenv("EXP_UPFRAC") ? atof(getenv("EXP_UPFRAC")) : 0.03;
  const float front_ext = m.up_points[id] < exp_upfrac * object.p_B.size() ? exp_front : 0.0f;
  static const double exp_bottom = getenv("EXP_BOTTOM") ? atof(getenv("EXP_BOTTOM")) : -1;
  const int region_bottom = exp_bottom < 0 ? 0 : static_cast<int>(std::floor((object.bounds.min().z() - exp_bottom - lo.z()) / h));
  for (int ix = 0; ix < nx; ++ix) {
    for (int iy = 0; iy < ny; ++iy) {
      const int column = ix * ny + iy;
      const int z0 = std::max(0, lz.lo[column]);
      const int z1 = std::min(nz - 1, lz.hi[column]);
      const float top_z = top[column];
      const int region_top =
          top_z == kNoHeight ? -1 : static_cast<int>(std::floor((top_z - lo.z()) / h));
      const Eigen::Vector3f pc = c0 + static_cast<float>(ix) * dx + static_cast<float>(iy) * dy;
      float* out = &grid.values[grid.Index(ix, iy, 0)];
      for (int iz = z0; iz <= z1; ++iz) {
        const int ty = iz * nx + ix, tx = iy * nz + iz;
        if (iy < ly.lo[ty] || iy > ly.hi[ty] || ix < lx.lo[tx] || ix > lx.hi[tx]) continue;
        const bool in_region = iz <= region_top && iz >= region_bottom;
        const Eigen::Vector3f p = pc + static_cast<float>(iz) * dz;
        float value = in_region ? -1.0f : 1.0f;  // unknown: the completion decides
        if (p.z() > 1e-4f) {
          const float inv = 1.0f / p.z();
          const float fu = fx * p.x() * inv + cx, fv = fy * p.y() * inv + cy;
          if (fu >= 0 && fv >= 0 && fu < w && fv < hgt) {
            const int pix = static_cast<int>(fv) * m.width + static_cast<int>(fu);
            const float d = m.depth[pix];
            const uint8_t seen = m.ids[pix];
            if (d <= 0) {
              if (seen == kMaskBackground) value = 1.0f;  // nothing there to the far plane
            } else {
              const float sdf = d - p.z();
              if (sdf >= 0) {
                value = seen == self ? std::min(sdf * inv_trunc, 1.0f) : 1.0f;
              } else if (seen == self && sdf * inv_trunc > -1.0f) {
                value = sdf * inv_trunc;
              } else {
                value = (in_region && (seen != self || -sdf <= max_extent)) || (seen == self && -sdf <= exp_ray) || (seen == self && m.front[pix] && -sdf <= front_ext) ? -1.0f : 1.0f;
              }
            }
          }
        }
        out[iz] = value;
      }
    }
  }
  return grid;
}

}  // namespace stowsim::perception
