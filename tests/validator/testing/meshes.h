#pragma once
/// @file Small closed meshes with exact analytic signed distances, for the validator tests.
///
/// Each shape is built in its own frame S and placed by X_BS; the analytic SDF
/// takes a point in B. Every mesh is closed, outward-wound and has shared
/// vertices (as a welded mesh file would).

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include <Eigen/Geometry>

#include "core/geometry.h"
#include "core/rng.h"

namespace stowsim::validator::testing {

/// Seed and count for property tests, overridable from the environment
/// (STOWSIM_TEST_SEED, STOWSIM_TEST_COUNT) so a failure can be replayed.
inline uint64_t TestSeed() {
  const char* env = std::getenv("STOWSIM_TEST_SEED");
  return env != nullptr ? std::strtoull(env, nullptr, 10) : 20240607ULL;
}
inline int TestCount(int fallback) {
  const char* env = std::getenv("STOWSIM_TEST_COUNT");
  return env != nullptr ? std::atoi(env) : fallback;
}

/// A uniformly random rotation (unit quaternion from four normals).
inline Eigen::Matrix3d RandomRotation(Rng& rng) {
  Eigen::Quaterniond q(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal());
  q.normalize();
  return q.toRotationMatrix();
}

inline Eigen::Isometry3d Pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

/// Extrudes a counter-clockwise polygon in the xy-plane of S over z in
/// [-half_height, half_height]. Caps are fans from polygon vertex 0, so the
/// polygon must be star-shaped from that vertex.
inline TriangleMesh ExtrudedPolygon(const std::vector<Eigen::Vector2d>& polygon, double half_height,
                                    const Eigen::Isometry3d& X_BS) {
  TriangleMesh m;
  const int n = static_cast<int>(polygon.size());
  for (const double z : {-half_height, half_height}) {
    for (const Eigen::Vector2d& q : polygon)
      m.vertices.push_back(X_BS * Eigen::Vector3d(q.x(), q.y(), z));
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    m.triangles.emplace_back(i, j, n + j);  // side quad, outward for a CCW polygon
    m.triangles.emplace_back(i, n + j, n + i);
  }
  for (int i = 1; i + 1 < n; ++i) {
    m.triangles.emplace_back(0, i + 1, i);          // bottom cap, facing -z
    m.triangles.emplace_back(n, n + i, n + i + 1);  // top cap, facing +z
  }
  return m;
}

/// Exact SDF of a polygon in 2-D (negative inside): distance to its edges,
/// sign by crossing parity.
inline double PolygonSdf(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& q) {
  double best = INFINITY;
  bool inside = false;
  const int n = static_cast<int>(polygon.size());
  for (int i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = polygon[j];
    const Eigen::Vector2d& b = polygon[i];
    const Eigen::Vector2d ab = b - a;
    const double t = std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (q - (a + t * ab)).norm());
    if ((a.y() > q.y()) != (b.y() > q.y()) &&
        q.x() < a.x() + (q.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y())) {
      inside = !inside;
    }
  }
  return inside ? -best : best;
}

/// Exact SDF of an extruded polygon (see ExtrudedPolygon) at p_B.
inline double ExtrudedPolygonSdf(const std::vector<Eigen::Vector2d>& polygon, double half_height,
                                 const Eigen::Isometry3d& X_BS, const Eigen::Vector3d& p_B) {
  const Eigen::Vector3d p_S = X_BS.inverse() * p_B;
  const Eigen::Vector2d w(PolygonSdf(polygon, p_S.head<2>()), std::abs(p_S.z()) - half_height);
  return std::min(std::max(w.x(), w.y()), 0.0) + w.cwiseMax(0.0).norm();
}

/// A box of the given full sizes centred at S's origin.
struct Box {
  Eigen::Vector3d size;
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();

  std::vector<Eigen::Vector2d> Polygon() const {
    const double x = size.x() / 2, y = size.y() / 2;
    return {{-x, -y}, {x, -y}, {x, y}, {-x, y}};
  }
  TriangleMesh Mesh() const { return ExtrudedPolygon(Polygon(), size.z() / 2, X_BS); }
  double Sdf(const Eigen::Vector3d& p_B) const {
    const Eigen::Vector3d q = (X_BS.inverse() * p_B).cwiseAbs() - size / 2;
    return std::min(q.maxCoeff(), 0.0) + q.cwiseMax(0.0).norm();
  }
};

/// A regular prism with `segments` sides inscribed in a cylinder of `radius`
/// (axis z of S), `height` tall: the closed mesh of a cylinder.
struct Prism {
  double radius = 0.03, height = 0.1;
  int segments = 48;
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();

  std::vector<Eigen::Vector2d> Polygon() const {
    std::vector<Eigen::Vector2d> q;
    for (int i = 0; i < segments; ++i) {
      const double a = 2 * M_PI * i / segments;
      q.emplace_back(radius * std::cos(a), radius * std::sin(a));
    }
    return q;
  }
  TriangleMesh Mesh() const { return ExtrudedPolygon(Polygon(), height / 2, X_BS); }
  double Sdf(const Eigen::Vector3d& p_B) const {
    return ExtrudedPolygonSdf(Polygon(), height / 2, X_BS, p_B);
  }
};

/// An L-shaped prism (non-convex): legs `length` long and `thickness` thick in
/// the xy-plane of S, extruded `depth` along z.
struct LShape {
  double length = 0.10, thickness = 0.03, depth = 0.05;
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();

  std::vector<Eigen::Vector2d> Polygon() const {
    const double a = length, t = thickness;
    return {{0, 0}, {a, 0}, {a, t}, {t, t}, {t, a}, {0, a}};
  }
  TriangleMesh Mesh() const { return ExtrudedPolygon(Polygon(), depth / 2, X_BS); }
  double Sdf(const Eigen::Vector3d& p_B) const {
    return ExtrudedPolygonSdf(Polygon(), depth / 2, X_BS, p_B);
  }
};

}  // namespace stowsim::validator::testing
