#pragma once
/// @file Brute-force reference SDFs, independent of the validator's BVH,
/// pseudonormals, skirts and grids: every triangle is tested, closed meshes
/// take their sign from the winding number, walls theirs from their height field.

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <Eigen/Geometry>

#include "core/geometry.h"
#include "sim/pod.h"

namespace stowsim::validator::testing {

/// Closest point on triangle (a, b, c) to p, by projecting onto the plane when
/// that lands inside and otherwise clamping onto the three edges.
inline Eigen::Vector3d ReferenceClosestOnTriangle(const Eigen::Vector3d& p,
                                                  const Eigen::Vector3d& a,
                                                  const Eigen::Vector3d& b,
                                                  const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
  const Eigen::Vector3d q = p - n * n.dot(p - a);
  const auto inside_edge = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    return (v - u).cross(q - u).dot(n) >= 0;
  };
  if (inside_edge(a, b) && inside_edge(b, c) && inside_edge(c, a)) return q;
  Eigen::Vector3d best = a;
  for (const auto& [u, v] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
    const double t = std::clamp((p - u).dot(v - u) / (v - u).squaredNorm(), 0.0, 1.0);
    const Eigen::Vector3d x = u + t * (v - u);
    if ((p - x).squaredNorm() < (p - best).squaredNorm()) best = x;
  }
  return best;
}

inline double ReferenceUnsignedDistance(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d q = ReferenceClosestOnTriangle(p, mesh.vertices[t[0]],
                                                         mesh.vertices[t[1]], mesh.vertices[t[2]]);
    best = std::min(best, (p - q).squaredNorm());
  }
  return std::sqrt(best);
}

/// Winding number of a closed mesh around p (solid angles, Van Oosterom & Strackee).
inline double ReferenceWindingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double total = 0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]] - p, b = mesh.vertices[t[1]] - p,
                          c = mesh.vertices[t[2]] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    total += 2 * std::atan2(a.dot(b.cross(c)),
                            la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb);
  }
  return total / (4 * M_PI);
}

/// SDF of a closed outward-wound mesh, negative inside.
inline double ReferenceClosedSdf(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  const double d = ReferenceUnsignedDistance(mesh, p);
  return ReferenceWindingNumber(mesh, p) > 0.5 ? -d : d;
}

/// A pod wall made as sim does it: the nominal n x n grid with every node moved
/// along the face's outward normal by `displacement(u, v)` (u, v in [0, 1]).
template <typename Displacement>
TriangleMesh DisplacedWall(const PodGeometry& pod, WallFace face, int n,
                           Displacement displacement) {
  TriangleMesh wall = pod.NominalWall(face, n);
  const Eigen::Vector3d normal = PodGeometry::OutwardNormal(face);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      wall.vertices[j * n + i] +=
          normal * displacement(static_cast<double>(i) / (n - 1), static_cast<double>(j) / (n - 1));
    }
  }
  return wall;
}

/// SDF of the solid beyond a displaced wall (see DisplacedWall) whose surface
/// continues as the nominal plane outside its rectangle: distance to the
/// triangles and to the plane with the rectangle cut out; sign from the side of
/// the height field (positive toward the bin).
inline double ReferenceWallSdf(const TriangleMesh& wall, const PodGeometry& pod, WallFace face,
                               int n, const Eigen::Vector3d& p) {
  const TriangleMesh nominal = pod.NominalWall(face, n);
  const Eigen::Vector3d out = PodGeometry::OutwardNormal(face);
  const Eigen::Vector3d c00 = nominal.vertices[0];
  const Eigen::Vector3d du = nominal.vertices[n - 1] - c00;
  const Eigen::Vector3d dv = nominal.vertices[n * (n - 1)] - c00;
  // Local coordinates: u, v in [0, 1] over the rectangle, h into the bin.
  const double u = (p - c00).dot(du) / du.squaredNorm();
  const double v = (p - c00).dot(dv) / dv.squaredNorm();
  const double h = -(p - c00).dot(out);
  const bool over = u >= 0 && u <= 1 && v >= 0 && v <= 1;
  double distance = ReferenceUnsignedDistance(wall, p);
  if (over) {
    const double to_rim =
        std::min({u * du.norm(), (1 - u) * du.norm(), v * dv.norm(), (1 - v) * dv.norm()});
    distance = std::min(distance, std::hypot(h, to_rim));
  } else {
    distance = std::min(distance, std::abs(h));
  }
  double surface_h = 0;  // the height field's height into the bin at (u, v)
  if (over) {
    const double gu = u * (n - 1), gv = v * (n - 1);
    const int i = std::min(static_cast<int>(gu), n - 2), j = std::min(static_cast<int>(gv), n - 2);
    const double s = gu - i, t = gv - j;
    const auto height = [&](int a) { return -(wall.vertices[a] - c00).dot(out); };
    const int a = j * n + i, b = a + 1, c = a + n, d = c + 1;  // split along b-c, as NominalWall
    surface_h = s + t <= 1 ? height(a) + s * (height(b) - height(a)) + t * (height(c) - height(a))
                           : height(d) + (1 - s) * (height(c) - height(d)) +
                                 (1 - t) * (height(b) - height(d));
  }
  return h >= surface_h ? distance : -distance;
}

}  // namespace stowsim::validator::testing
