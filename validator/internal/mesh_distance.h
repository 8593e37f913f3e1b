#pragma once
/// @file Exact signed distance from a point to a triangle mesh.
///
/// The unsigned distance is exact (closest point on each candidate triangle,
/// Ericson, "Real-Time Collision Detection" §5.1.5, with an axis-aligned
/// bounding-volume hierarchy to prune triangles). The sign comes from the
/// angle-weighted pseudonormal of the closest feature (face, edge or vertex;
/// Bærentzen & Aanæs 2005), which is exact for a closed manifold mesh and for
/// an open surface wherever the closest point is not on its boundary. Where a
/// closed mesh is defective (an edge not shared by exactly two oppositely
/// wound triangles: a hole's rim, a non-manifold edge) and the closest point
/// lies on such an edge or one of its vertices, the sign comes from the
/// generalized winding number instead (Jacobson et al. 2013), which tolerates
/// holes; it costs O(triangles), but only those queries pay it.
///
/// Frames: whatever frame the mesh is in (the bin frame B in this module).
/// Units: metres. Positive outside the solid: on the side the triangles' normals
/// point to (counter-clockwise winding seen from that side).

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "core/geometry.h"

namespace stowsim::validator::internal {

/// Which part of a triangle (a, b, c) holds the closest point.
enum class TriangleFeature : uint8_t {
  kFace = 0,
  kEdgeAB = 1,
  kEdgeBC = 2,
  kEdgeCA = 3,
  kVertexA = 4,
  kVertexB = 5,
  kVertexC = 6,
};

/// The closest point of one triangle to a query point.
struct TriangleClosest {
  Eigen::Vector3d point;
  double sq_distance = 0;
  TriangleFeature feature = TriangleFeature::kFace;
};

/// Closest point on triangle (a, b, c) to p, and which feature it lies on.
/// A degenerate triangle gives a point on it and some consistent feature.
TriangleClosest ClosestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// The result of a nearest-triangle query.
struct MeshClosest {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< closest point on the mesh
  double sq_distance = 0;
  int triangle = -1;  ///< internal triangle index (a hint for later queries)
  TriangleFeature feature = TriangleFeature::kFace;
};

/// How the inside of a mesh is decided.
enum class SignMode {
  /// Closed item-like meshes: pseudonormals, the winding number at defects.
  kClosed,
  /// Open surfaces (walls): pseudonormals always; the solid is on the side
  /// opposite the triangle normals.
  kOpenSurface,
};

/// A triangle mesh prepared for exact distance queries. Vertices that coincide
/// exactly are welded first and zero-area triangles dropped, so meshes whose
/// files split vertices per face still get connected pseudonormals.
class MeshDistance {
 public:
  MeshDistance() = default;
  MeshDistance(const TriangleMesh& mesh, SignMode mode);

  int num_triangles() const { return static_cast<int>(tris_.size()); }
  /// Whether every edge is shared by exactly two triangles wound oppositely.
  bool watertight() const { return watertight_; }
  /// Bounds of the (welded) mesh; empty for a mesh without triangles.
  const Eigen::AlignedBox3d& bounds() const { return bounds_; }

  /// Closest point over all triangles. `hint` (an internal triangle index from
  /// an earlier query near p, or -1) only speeds the search up. Requires at
  /// least one triangle.
  MeshClosest Nearest(const Eigen::Vector3d& p, int hint = -1) const;
  /// The closest point if one lies strictly closer than sqrt(max_sq_distance);
  /// otherwise triangle = -1 (and sq_distance = max_sq_distance). Prunes far
  /// more of the hierarchy than Nearest for points far from the mesh.
  MeshClosest NearestWithin(const Eigen::Vector3d& p, int hint, double max_sq_distance) const;

  /// +1 outside, -1 inside, 0 on the surface, for the closest point c of p.
  double Sign(const Eigen::Vector3d& p, const MeshClosest& c) const;

  /// Signed distance (m), negative inside; optionally the closest triangle.
  double SignedDistance(const Eigen::Vector3d& p, int hint = -1, int* triangle = nullptr) const;

  /// Unit gradient of the signed distance at p (sign from Sign()) given its
  /// closest point c: the direction in which the SDF grows; the feature's
  /// pseudonormal when p is on the surface.
  Eigen::Vector3d Gradient(const Eigen::Vector3d& p, const MeshClosest& c, double sign) const;

  /// Generalized winding number of the mesh around p (1 inside a closed
  /// outward-wound mesh, 0 outside). O(triangles).
  double WindingNumber(const Eigen::Vector3d& p) const;

 private:
  struct Triangle {
    Eigen::Vector3d a, b, c;
    double plane_offset = 0;  ///< normal[kFace] . a
    uint8_t defective = 0;    ///< bit f: feature f touches a defective edge (closed meshes)
    /// Pseudonormals indexed by TriangleFeature: face, edges AB/BC/CA, vertices A/B/C.
    Eigen::Vector3d normal[7];
  };
  struct Node {
    Eigen::AlignedBox3d box;
    int first = 0;  ///< leaf: first triangle; inner: index of the left child (right = first + 1)
    int count = 0;  ///< leaf: number of triangles; 0 for an inner node
  };

  /// Median-split BVH over the triangle centroids; reorders tris_ into leaf order.
  void BuildHierarchy(const std::vector<Eigen::Vector3d>& centroids);
  void Test(int t, const Eigen::Vector3d& p, MeshClosest* best) const;

  std::vector<Triangle> tris_;  // in BVH leaf order
  std::vector<Node> nodes_;
  Eigen::AlignedBox3d bounds_;
  SignMode mode_ = SignMode::kClosed;
  bool watertight_ = false;
};

}  // namespace stowsim::validator::internal
