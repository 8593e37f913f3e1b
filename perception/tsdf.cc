#include "perception/tsdf.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "perception/internal/p2_wall_field.h"

namespace stowsim::perception {
namespace {

constexpr float kNoHeight = -std::numeric_limits<float>::infinity();

/// An object's back-projected points (B), their bounds, and how many face up.
struct ObjectPoints {
  std::vector<Eigen::Vector3f> p_B;
  Eigen::AlignedBox3d bounds;
  int up_points = 0;
};

/// Per-grid index limits along one axis from the walls across that axis:
/// sample idx[axis] is inside iff lo[t] <= idx[axis] <= hi[t], where t =
/// iu * n[v] + iv over the other two axes (u, v) = ((axis + 1) % 3, (axis + 2) % 3).
struct AxisLimits {
  std::vector<int> lo, hi;
};

/// The highest point per column of the grid's (x, y) cells over the convex hull
/// of the columns holding points; hull columns without points take the top of
/// their neighbours (spread outward from the observed ones). kNoHeight outside.
std::vector<float> FootprintTops(const ObjectPoints& object, const ScalarGrid& grid) {
  const int nx = grid.size.x(), ny = grid.size.y();
  const double h = grid.spacing;
  std::vector<float> top(static_cast<size_t>(nx) * ny, kNoHeight);
  for (const Eigen::Vector3f& p : object.p_B) {
    const int ix = static_cast<int>(std::lround((p.x() - grid.origin.x()) / h));
    const int iy = static_cast<int>(std::lround((p.y() - grid.origin.y()) / h));
    if (ix < 0 || iy < 0 || ix >= nx || iy >= ny) continue;
    float& t = top[ix * ny + iy];
    t = std::max(t, p.z());
  }
  std::vector<cv::Point> cells;
  for (int ix = 0; ix < nx; ++ix) {
    for (int iy = 0; iy < ny; ++iy) {
      if (top[ix * ny + iy] != kNoHeight) cells.emplace_back(iy, ix);
    }
  }
  if (cells.empty()) return top;
  std::vector<cv::Point> hull;
  cv::convexHull(cells, hull);
  cv::Mat in_hull(nx, ny, CV_8U, cv::Scalar(0));
  cv::fillConvexPoly(in_hull, hull, cv::Scalar(1));
  std::vector<float> next;
  for (int pass = 0; pass < nx + ny; ++pass) {
    bool missing = false;
    next = top;
    for (int ix = 0; ix < nx; ++ix) {
      const uint8_t* row = in_hull.ptr<uint8_t>(ix);
      for (int iy = 0; iy < ny; ++iy) {
        if (!row[iy] || top[ix * ny + iy] != kNoHeight) continue;
        float best = kNoHeight;
        for (int jx = std::max(0, ix - 1); jx <= std::min(nx - 1, ix + 1); ++jx) {
          for (int jy = std::max(0, iy - 1); jy <= std::min(ny - 1, iy + 1); ++jy) {
            best = std::max(best, top[jx * ny + jy]);
          }
        }
        next[ix * ny + iy] = best;
        missing |= best == kNoHeight;
      }
    }
    top.swap(next);
    if (!missing) break;
  }
  return top;
}

/// How far completion reaches behind the observed surface (m): along the
/// camera rays, and, for an object whose top is unseen, behind its upright
/// (front) surfaces.
struct CompletionReach {
  double ray = 0, front = 0;
  double farthest() const { return std::max(ray, front); }
};

CompletionReach CompletionReachOf(double coverage, const ObjectPoints& object,
                                  const TsdfOptions& o) {
  const double dense = std::clamp(
      (coverage - o.dense_coverage_lo) / std::max(1e-9, o.dense_coverage_hi - o.dense_coverage_lo),
      0.0, 1.0);
  CompletionReach reach;
  reach.ray = dense * o.max_depth_extent;
  const bool top_seen = object.up_points >= o.top_fraction * object.p_B.size();
  reach.front = top_seen ? 0.0 : std::max(o.front_extent, reach.ray);
  return reach;
}

/// The value of one sample of an object's grid from the observation (row-major
/// images of the camera): the truncated signed distance to the object's
/// observed surface in front of it, -1 inside its completion, 1 where free,
/// the completion region's value where unseen.
struct SampleValues {
  CameraIntrinsics shifted;  ///< the camera's, principal point +0.5 (see Value)
  int width = 0;
  float width_f = 0, height_f = 0;
  const float* depth = nullptr;      ///< 0 = no return
  const uint8_t* ids = nullptr;      ///< instance ids
  const uint8_t* upright = nullptr;  ///< 1 where the surface normal is near horizontal
  float inv_trunc = 0, max_extent = 0, ray_extent = 0, front_extent = 0;
  uint8_t self = 0;  ///< the object's instance id

  /// p_C: the sample in the camera frame; in_region: under the object's
  /// footprint; beside: outside its lateral margin (no ray or front completion).
  float Value(const Eigen::Vector3f& p_C, bool in_region, bool beside) const {
    const float unseen = in_region ? -1.0f : 1.0f;  // the completion region decides
    if (!(p_C.z() > 1e-4f)) return unseen;
    // Truncating a projection >= 0 with the shifted principal point rounds it
    // to the nearest pixel centre.
    const Eigen::Vector2f uv = shifted.Project(p_C);
    const float fu = uv.x(), fv = uv.y();
    if (!(fu >= 0 && fv >= 0 && fu < width_f && fv < height_f)) return unseen;
    const int pix = static_cast<int>(fv) * width + static_cast<int>(fu);
    const float d = depth[pix];
    const uint8_t seen = ids[pix];
    if (d <= 0) return seen == kMaskBackground ? 1.0f : unseen;  // the ray met nothing: free
    const float sdf = d - p_C.z();
    if (sdf >= 0) {  // in front of the observed surface: free
      return seen == self ? std::min(sdf * inv_trunc, 1.0f) : 1.0f;
    }
    if (seen != self) return unseen;  // behind another element's surface
    const float behind = -sdf;
    if (behind * inv_trunc < 1.0f) return sdf * inv_trunc;
    const bool inside =
        (in_region && behind <= max_extent) ||
        (!beside && (behind <= ray_extent || (upright[pix] && behind <= front_extent)));
    return inside ? -1.0f : 1.0f;
  }
};

}  // namespace

struct ObjectFusion::Impl {
  TsdfOptions options;
  int width = 0, height = 0;
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_BC, X_CB;
  std::vector<float> depth;      ///< row-major, 0 = no return
  std::vector<uint8_t> ids;      ///< row-major instance ids
  std::vector<uint8_t> upright;  ///< 1 where the surface normal is near horizontal
  internal::WallFields walls;
  Eigen::AlignedBox3d bin;  ///< bounds of the wall surfaces
  double coverage = 0;
  std::vector<int> object_ids;
  std::array<ObjectPoints, 256> objects;

  AxisLimits Limits(int axis, const ScalarGrid& grid) const;
  bool LocalGrid(const ObjectPoints& object, double reach, ScalarGrid* grid) const;
  SampleValues SamplerFor(int id, const CompletionReach& reach) const;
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
  m.intrinsics = k;
  m.X_BC = observation.X_BC;
  m.X_CB = observation.X_BC.inverse();
  m.walls = internal::MakeWallFields(walls);
  for (const TriangleMesh& w : walls) m.bin.extend(w.Bounds());

  const int n = m.width * m.height;
  m.depth.resize(n);
  m.ids.resize(n);
  std::vector<int> holes;
  std::array<int, 256> pixels{};
  for (int v = 0; v < m.height; ++v) {
    const float* d = observation.depth.ptr<float>(v);
    const uint8_t* id = observation.mask.ptr<uint8_t>(v);
    for (int u = 0; u < m.width; ++u) {
      const int i = v * m.width + u;
      const bool valid = std::isfinite(d[u]) && d[u] > 0;
      m.depth[i] = valid ? d[u] : 0.0f;
      m.ids[i] = id[u];
      ++pixels[id[u]];
      if (!valid && id[u] != kMaskBackground) holes.push_back(i);
    }
  }
  int object_pixels = 0;
  for (int id = kFirstItemId; id < 256; ++id) object_pixels += pixels[id];
  const int far_pixels =
      pixels[WallMaskId(WallFace::kBottom)] + pixels[WallMaskId(WallFace::kBack)];
  m.coverage = object_pixels + far_pixels > 0
                   ? static_cast<double>(object_pixels) / (object_pixels + far_pixels)
                   : 0.0;

  // Fill dropouts from valid same-id neighbours (Jacobi passes over the holes).
  std::vector<float> filled;
  for (int pass = 0; pass < options.fill_passes && !holes.empty(); ++pass) {
    filled.assign(holes.size(), 0.0f);
    for (size_t h = 0; h < holes.size(); ++h) {
      const int i = holes[h], u = i % m.width, v = i / m.width;
      float sum = 0;
      int count = 0;
      for (int vv = std::max(0, v - 1); vv <= std::min(m.height - 1, v + 1); ++vv) {
        for (int uu = std::max(0, u - 1); uu <= std::min(m.width - 1, u + 1); ++uu) {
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

  // Object points and surface orientations, from the back-projected cloud.
  const int min_points = std::max(1, options.min_object_pixels);
  std::array<int, 256> counts{};
  for (size_t i = 0; i < cloud.size(); ++i) ++counts[cloud.id[i]];
  for (int id = kFirstItemId; id < 256; ++id) {
    if (counts[id] < min_points) continue;
    m.object_ids.push_back(id);
    m.objects[id].p_B.reserve(counts[id]);
  }
  m.upright.assign(n, 0);
  for (size_t i = 0; i < cloud.size(); ++i) {
    const int id = cloud.id[i];
    if (id < kFirstItemId || counts[id] < min_points) continue;
    ObjectPoints& object = m.objects[id];
    object.p_B.push_back(cloud.p_B[i].cast<float>());
    object.bounds.extend(cloud.p_B[i]);
    const Eigen::Vector3d& normal = cloud.n_B[i];
    if (normal.z() > 0.7) ++object.up_points;
    if (normal.squaredNorm() > 0.5 && std::abs(normal.z()) < 0.5) m.upright[cloud.pixel[i]] = 1;
  }
}

ObjectFusion::~ObjectFusion() = default;

const std::vector<int>& ObjectFusion::object_ids() const { return impl_->object_ids; }

double ObjectFusion::coverage() const { return impl_->coverage; }

AxisLimits ObjectFusion::Impl::Limits(int axis, const ScalarGrid& grid) const {
  const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
  const int nu = grid.size[ua], nv = grid.size[va];
  AxisLimits limits;
  limits.lo.assign(static_cast<size_t>(nu) * nv, 0);
  limits.hi.assign(static_cast<size_t>(nu) * nv, grid.size[axis] - 1);
  for (const internal::WallField& wall : walls) {
    if (wall.empty() || wall.axis() != axis) continue;
    // Skip a wall that no sample of the grid can be beyond.
    const double first = grid.origin[axis], last = first + (grid.size[axis] - 1) * grid.spacing;
    if (wall.outward() > 0 ? last <= wall.inner() : first >= wall.inner()) continue;
    for (int iu = 0; iu < nu; ++iu) {
      for (int iv = 0; iv < nv; ++iv) {
        const double h =
            wall.Height(grid.origin[ua] + iu * grid.spacing, grid.origin[va] + iv * grid.spacing);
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

/// The local grid of `object`: its points' bounds plus a margin, pushed back
/// along the camera rays by the completion's reach, down to the floor, inside
/// the bin, filled with 1 (free). False, `grid` untouched, where that is empty.
bool ObjectFusion::Impl::LocalGrid(const ObjectPoints& object, double reach,
                                   ScalarGrid* grid) const {
  const double h = options.voxel;
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(options.truncation + 2 * h);
  Eigen::AlignedBox3d box(object.bounds.min() - margin, object.bounds.max() + margin);
  if (reach > 0) {
    const Eigen::Vector3d camera = X_BC.translation();
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d p = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
      const double depth_C = std::max(1e-3, (X_CB * p).z());
      box.extend(p + (p - camera) * (reach / depth_C));
    }
  }
  const Eigen::Vector3d pad = Eigen::Vector3d::Constant(h);
  Eigen::Vector3d lo = box.min().cwiseMax(bin.min() - pad);
  const Eigen::Vector3d hi = box.max().cwiseMin(bin.max() + pad);
  lo.z() = bin.min().z() - h;
  if ((hi.array() <= lo.array()).any()) return false;
  const Eigen::Vector3i n = ((hi - lo) / h).array().ceil().cast<int>() + 1;
  grid->Reset(lo, h, n, 1.0f);
  return true;
}

SampleValues ObjectFusion::Impl::SamplerFor(int id, const CompletionReach& reach) const {
  SampleValues v;
  v.shifted = intrinsics;
  v.shifted.cx += 0.5;
  v.shifted.cy += 0.5;
  v.width = width;
  v.width_f = static_cast<float>(width);
  v.height_f = static_cast<float>(height);
  v.depth = depth.data();
  v.ids = ids.data();
  v.upright = upright.data();
  v.inv_trunc = static_cast<float>(1.0 / options.truncation);
  v.max_extent = static_cast<float>(options.max_depth_extent);
  v.ray_extent = static_cast<float>(reach.ray);
  v.front_extent = static_cast<float>(reach.front);
  v.self = static_cast<uint8_t>(id);
  return v;
}

ScalarGrid ObjectFusion::Fuse(int id) const {
  const Impl& m = *impl_;
  const TsdfOptions& o = m.options;
  ScalarGrid grid;
  if (id < kFirstItemId || id > 255 || m.objects[id].p_B.empty()) return grid;
  const ObjectPoints& object = m.objects[id];
  const CompletionReach reach = CompletionReachOf(m.coverage, object, o);
  if (!m.LocalGrid(object, reach.farthest(), &grid)) return grid;
  const double h = grid.spacing;
  const Eigen::Vector3d lo = grid.origin;
  const int nx = grid.size.x(), ny = grid.size.y(), nz = grid.size.z();

  const std::vector<float> top = FootprintTops(object, grid);
  const AxisLimits lx = m.Limits(0, grid), ly = m.Limits(1, grid), lz = m.Limits(2, grid);
  const SampleValues sampler = m.SamplerFor(id, reach);
  // p_C of sample (ix, iy, iz) = c0 + ix dx + iy dy + iz dz.
  const Eigen::Matrix3d R = m.X_CB.linear();
  const Eigen::Vector3f c0 = (m.X_CB * lo).cast<float>();
  const Eigen::Vector3f dx = (h * R.col(0)).cast<float>();
  const Eigen::Vector3f dy = (h * R.col(1)).cast<float>();
  const Eigen::Vector3f dz = (h * R.col(2)).cast<float>();
  // The columns iy the ray and front completion may fill (lateral_margin).
  const double y_lo = object.bounds.min().y() - o.lateral_margin;
  const double y_hi = object.bounds.max().y() + o.lateral_margin;

  for (int ix = 0; ix < nx; ++ix) {
    for (int iy = 0; iy < ny; ++iy) {
      const int column = ix * ny + iy;
      const double y_B = lo.y() + iy * h;
      const bool beside = y_B < y_lo || y_B > y_hi;
      const int z0 = std::max(0, lz.lo[column]);
      const int z1 = std::min(nz - 1, lz.hi[column]);
      const float top_z = top[column];
      // Samples iz <= region_top are under the object's footprint.
      const int region_top =
          top_z == kNoHeight ? -1 : static_cast<int>(std::floor((top_z - lo.z()) / h));
      const Eigen::Vector3f pc = c0 + static_cast<float>(ix) * dx + static_cast<float>(iy) * dy;
      float* out = &grid.values[grid.Index(ix, iy, 0)];
      for (int iz = z0; iz <= z1; ++iz) {
        const int ty = iz * nx + ix, tx = iy * nz + iz;
        if (iy < ly.lo[ty] || iy > ly.hi[ty] || ix < lx.lo[tx] || ix > lx.hi[tx]) continue;
        out[iz] = sampler.Value(pc + static_cast<float>(iz) * dz, iz <= region_top, beside);
      }
    }
  }
  return grid;
}

}  // namespace stowsim::perception
