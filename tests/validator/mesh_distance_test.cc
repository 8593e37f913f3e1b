// Exact point-to-mesh distances (validator/internal/mesh_distance.h) against a
// brute-force reference that tests every triangle and takes its sign from the
// winding number.
//
// Invariants (seeded; STOWSIM_TEST_SEED and STOWSIM_TEST_COUNT replay or widen):
//  - the closest point on a triangle is as close as the reference's and lies on
//    the feature it names;
//  - on every item mesh in assets/items (scaled, rotated) the signed distance
//    equals the reference to 1e-9 m with the reference's sign, whatever hint;
//  - a box with split per-face vertices is welded into a watertight mesh;
//  - a mesh with a hole falls back to the winding number and keeps its signs.
#include "validator/internal/mesh_distance.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/rng.h"
#include "io/mesh/mesh_io.h"
#include "tests/validator/testing/meshes.h"
#include "tests/validator/testing/reference_sdf.h"

namespace stowsim::validator {
namespace {

using internal::ClosestPointOnTriangle;
using internal::MeshDistance;
using internal::SignMode;
using internal::TriangleClosest;
using internal::TriangleFeature;
using testing::TestCount;
using testing::TestSeed;

Eigen::Vector3d RandomPoint(Rng& rng, double r) {
  return Eigen::Vector3d(rng.Uniform(-r, r), rng.Uniform(-r, r), rng.Uniform(-r, r));
}

double SegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& b) {
  const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (p - (a + t * (b - a))).norm();
}

TEST(MeshDistanceTest, ClosestPointOnTriangleMatchesReferenceAndNamesItsFeature) {
  Rng rng(TestSeed());
  for (int n = 0; n < TestCount(20000); ++n) {
    const Eigen::Vector3d a = RandomPoint(rng, 1), b = RandomPoint(rng, 1), c = RandomPoint(rng, 1);
    if ((b - a).cross(c - a).norm() < 1e-3) continue;
    const Eigen::Vector3d p = RandomPoint(rng, 2);
    const TriangleClosest got = ClosestPointOnTriangle(p, a, b, c);
    const Eigen::Vector3d want = testing::ReferenceClosestOnTriangle(p, a, b, c);
    ASSERT_NEAR(std::sqrt(got.sq_distance), (p - want).norm(), 1e-9);
    ASSERT_NEAR(got.sq_distance, (p - got.point).squaredNorm(), 1e-12);
    switch (got.feature) {
      case TriangleFeature::kVertexA:
        EXPECT_EQ(got.point, a);
        break;
      case TriangleFeature::kVertexB:
        EXPECT_EQ(got.point, b);
        break;
      case TriangleFeature::kVertexC:
        EXPECT_EQ(got.point, c);
        break;
      case TriangleFeature::kEdgeAB:
        EXPECT_LT(SegmentDistance(got.point, a, b), 1e-9);
        break;
      case TriangleFeature::kEdgeBC:
        EXPECT_LT(SegmentDistance(got.point, b, c), 1e-9);
        break;
      case TriangleFeature::kEdgeCA:
        EXPECT_LT(SegmentDistance(got.point, c, a), 1e-9);
        break;
      case TriangleFeature::kFace: {
        // The offset from the plane's foot is along the normal.
        const Eigen::Vector3d normal = (b - a).cross(c - a).normalized();
        EXPECT_LT((p - got.point).cross(normal).norm(), 1e-9);
        break;
      }
    }
  }
}

TEST(MeshDistanceTest, AssetMeshesMatchTheBruteForceReference) {
  Rng rng(TestSeed() + 1);
  for (const char* name : {"book", "bottle", "box", "cylinder", "dome", "hex_prism", "polybag",
                           "pouch", "rock", "wedge"}) {
    const std::string path = std::string(STOWSIM_SOURCE_ROOT) + "/assets/items/" + name + ".obj";
    TriangleMesh mesh = io::LoadMesh(path);
    // Fit into an 8 cm box and turn it.
    const Eigen::AlignedBox3d box = mesh.Bounds();
    mesh = mesh.Transformed(Eigen::Translation3d(-box.center()) * Eigen::Isometry3d::Identity())
               .Scaled(Eigen::Vector3d::Constant(0.08 / box.sizes().maxCoeff()))
               .Transformed(
                   testing::Pose(testing::RandomRotation(rng), Eigen::Vector3d(0.1, 0, 0.05)));
    const MeshDistance distance(mesh, SignMode::kClosed);
    EXPECT_TRUE(distance.watertight()) << name;
    int inside = 0;
    for (int n = 0; n < TestCount(400); ++n) {
      const Eigen::Vector3d p = Eigen::Vector3d(0.1, 0, 0.05) + RandomPoint(rng, 0.07);
      const double want = testing::ReferenceClosedSdf(mesh, p);
      const int hint = static_cast<int>(rng.UniformInt(-1, distance.num_triangles() - 1));
      const double got = distance.SignedDistance(p, hint);
      ASSERT_NEAR(got, want, 1e-9) << name << " at " << p.transpose() << " hint " << hint;
      inside += want < 0;
    }
    EXPECT_GT(inside, 0) << name;
  }
}

TEST(MeshDistanceTest, SplitVerticesAreWelded) {
  // A box whose six faces each have their own four vertices (as a mesh file
  // with per-face normals stores it).
  const TriangleMesh shared = testing::Box{Eigen::Vector3d(0.1, 0.06, 0.04)}.Mesh();
  TriangleMesh split;
  for (const Eigen::Vector3i& t : shared.triangles) {
    const int base = static_cast<int>(split.vertices.size());
    for (int k = 0; k < 3; ++k) split.vertices.push_back(shared.vertices[t[k]]);
    split.triangles.emplace_back(base, base + 1, base + 2);
  }
  const MeshDistance distance(split, SignMode::kClosed);
  EXPECT_TRUE(distance.watertight());
  // Just outside an edge and a corner, where unwelded face normals mislead.
  EXPECT_NEAR(distance.SignedDistance(Eigen::Vector3d(0.051, 0.031, 0)), std::sqrt(2e-6), 1e-12);
  EXPECT_NEAR(distance.SignedDistance(Eigen::Vector3d(0.051, 0.031, 0.021)), std::sqrt(3e-6),
              1e-12);
  EXPECT_NEAR(distance.SignedDistance(Eigen::Vector3d(0.049, 0.029, 0.019)), -0.001, 1e-12);
}

TEST(MeshDistanceTest, MeshWithAHoleUsesTheWindingNumber) {
  TriangleMesh open = testing::Box{Eigen::Vector3d(0.1, 0.1, 0.1)}.Mesh();
  open.triangles.pop_back();
  const MeshDistance distance(open, SignMode::kClosed);
  EXPECT_FALSE(distance.watertight());
  EXPECT_NEAR(distance.SignedDistance(Eigen::Vector3d(0, 0, 0)), -0.05, 1e-12);
  EXPECT_NEAR(distance.SignedDistance(Eigen::Vector3d(0.01, 0.02, -0.03)), -0.02, 1e-12);
  EXPECT_NEAR(distance.SignedDistance(Eigen::Vector3d(0, 0, 0.08)), 0.03, 1e-12);
  EXPECT_NEAR(distance.SignedDistance(Eigen::Vector3d(0.07, 0, 0)), 0.02, 1e-12);
}

TEST(MeshDistanceTest, OpenSurfaceSignFollowsItsNormals) {
  // One square facing +z: above is outside (positive), below the solid.
  TriangleMesh square;
  square.vertices = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};
  const MeshDistance distance(square, SignMode::kOpenSurface);
  EXPECT_DOUBLE_EQ(distance.SignedDistance(Eigen::Vector3d(0.3, 0.2, 0.5)), 0.5);
  EXPECT_DOUBLE_EQ(distance.SignedDistance(Eigen::Vector3d(0.3, 0.2, -0.25)), -0.25);
  EXPECT_DOUBLE_EQ(distance.SignedDistance(Eigen::Vector3d(0, 0, 0)), 0);
}

}  // namespace
}  // namespace stowsim::validator
