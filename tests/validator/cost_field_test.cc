// CostField's signed-distance fields against exact references.
//
// Invariants (each over thousands of seeded random points; STOWSIM_TEST_SEED
// and STOWSIM_TEST_COUNT replay or widen a run):
//  - within CostField::kExactBand of an item's surface, inside and outside, the
//    field is within 1 mm of the analytic SDF of a box (several sizes and
//    rotations), of a 48- and a 64-sided prism (the polygonal cylinder itself,
//    so no chordal error enters), and of a non-convex L-shaped prism, whose
//    signs must all be right;
//  - farther than the band outside, the value is the band itself (a lower bound);
//  - flat walls give plane distances, also beyond their rectangles (the planes
//    extended); a bulged wall gives 0 on its surface, the right sign on both
//    sides and distances within 1 mm of a brute-force reference;
//  - the bottom element includes the lip;
//  - SdfAll equals Sdf element by element, bit for bit;
//  - SdfOrBound equals Sdf bit for bit below its threshold and otherwise lies
//    between the threshold and Sdf;
//  - with a narrower item band (the production policy's field), items match
//    the analytic SDF within that band and read as the band beyond it, and
//    every blade placement costs what it costs with the full band (to the
//    1 mm contract, 0.1 cm) with the same violation verdict; a band below the
//    items' 1 cm margin or above kExactBand is refused.
#include "validator/static_cost.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "core/rng.h"
#include "sim/pod.h"
#include "tests/validator/testing/cost_scene.h"
#include "tests/validator/testing/meshes.h"
#include "tests/validator/testing/reference_sdf.h"

namespace stowsim::validator {
namespace {

using stowsim::testing::NominalPod;
using testing::EmptyPod;
using testing::Pose;
using testing::RandomRotation;
using testing::TestCount;
using testing::TestSeed;

constexpr double kBand = CostField::kExactBand;
constexpr double kTolerance = 1e-3;  // the header's promise within the band
constexpr int kLeft = 0, kRight = 1, kTop = 2, kBottom = 3, kBack = 4;

/// Compares item 0 of a field holding only `mesh` against `reference` at
/// `count` random points within the band of its surface (half inside where
/// the solid allows). Returns the largest error; counts inside/outside points.
template <typename Reference>
double MaxItemError(const TriangleMesh& mesh, Reference reference, int count, Rng& rng, int* inside,
                    int* wrong_signs) {
  CostGeometry g = EmptyPod(NominalPod());
  g.items = {mesh};
  const CostField field(g);
  const int e = CostField::kNumWalls;
  const Eigen::AlignedBox3d box = mesh.Bounds();
  double worst = 0;
  *inside = *wrong_signs = 0;
  for (int n = 0; n < count;) {
    Eigen::Vector3d p;
    for (int a = 0; a < 3; ++a) p[a] = rng.Uniform(box.min()[a] - kBand, box.max()[a] + kBand);
    const double exact = reference(p);
    if (std::abs(exact) >= kBand) continue;
    // Oversample the inside and the first centimetre, where the costs are decided.
    if (exact > 0.01 && rng.Bernoulli(0.5)) continue;
    ++n;
    const double value = field.Sdf(e, p);
    worst = std::max(worst, std::abs(value - exact));
    if (exact < 0) ++*inside;
    if (std::abs(exact) > kTolerance && (value < 0) != (exact < 0)) ++*wrong_signs;
  }
  return worst;
}

TEST(CostFieldTest, BoxItemsMatchTheAnalyticSdf) {
  Rng rng(TestSeed());
  const std::vector<Eigen::Vector3d> sizes = {
      {0.10, 0.08, 0.06}, {0.14, 0.05, 0.04}, {0.16, 0.16, 0.02}, {0.05, 0.05, 0.14}};
  for (const Eigen::Vector3d& size : sizes) {
    for (int pose = 0; pose < 3; ++pose) {
      testing::Box box;
      box.size = size;
      box.X_BS = Pose(pose == 0 ? Eigen::Matrix3d::Identity() : RandomRotation(rng),
                      Eigen::Vector3d(0.14, 0.01, 0.09));
      int inside = 0, wrong = 0;
      const double worst = MaxItemError(
          box.Mesh(), [&](const Eigen::Vector3d& p) { return box.Sdf(p); }, TestCount(3000), rng,
          &inside, &wrong);
      EXPECT_LE(worst, kTolerance) << "box " << size.transpose() << " pose " << pose;
      EXPECT_EQ(wrong, 0);
      EXPECT_GT(inside, 100) << "the test should probe the inside too";
    }
  }
}

TEST(CostFieldTest, CylinderItemsMatchTheirPolygonalPrism) {
  Rng rng(TestSeed() + 1);
  for (const int segments : {48, 64}) {
    for (int pose = 0; pose < 3; ++pose) {
      testing::Prism prism;
      prism.segments = segments;
      prism.radius = rng.Uniform(0.02, 0.04);
      prism.height = rng.Uniform(0.06, 0.14);
      prism.X_BS = Pose(pose == 0 ? Eigen::Matrix3d::Identity() : RandomRotation(rng),
                        Eigen::Vector3d(0.15, -0.02, 0.08));
      const std::vector<Eigen::Vector2d> polygon = prism.Polygon();
      int inside = 0, wrong = 0;
      const double worst = MaxItemError(
          prism.Mesh(),
          [&](const Eigen::Vector3d& p) {
            return testing::ExtrudedPolygonSdf(polygon, prism.height / 2, prism.X_BS, p);
          },
          TestCount(3000), rng, &inside, &wrong);
      EXPECT_LE(worst, kTolerance) << segments << " segments, pose " << pose;
      EXPECT_EQ(wrong, 0);
      EXPECT_GT(inside, 100);
    }
  }
}

TEST(CostFieldTest, NonConvexLShapeHasRightSignsAndDistances) {
  Rng rng(TestSeed() + 2);
  for (int pose = 0; pose < 3; ++pose) {
    testing::LShape l;
    l.X_BS = Pose(pose == 0 ? Eigen::Matrix3d::Identity() : RandomRotation(rng),
                  Eigen::Vector3d(0.12, -0.05, 0.06));
    const std::vector<Eigen::Vector2d> polygon = l.Polygon();
    int inside = 0, wrong = 0;
    const double worst = MaxItemError(
        l.Mesh(),
        [&](const Eigen::Vector3d& p) {
          return testing::ExtrudedPolygonSdf(polygon, l.depth / 2, l.X_BS, p);
        },
        TestCount(4000), rng, &inside, &wrong);
    EXPECT_LE(worst, kTolerance) << "pose " << pose;
    EXPECT_EQ(wrong, 0);
    EXPECT_GT(inside, 100);
  }
}

TEST(CostFieldTest, LShapeNotchIsOutside) {
  // The notch of the L (the convex hull's missing corner) is empty space: a
  // convex-only method would call it inside.
  testing::LShape l;
  CostGeometry g = EmptyPod(NominalPod());
  g.items = {l.Mesh()};
  const CostField field(g);
  const int e = CostField::kNumWalls;
  const double a = l.length, t = l.thickness;
  EXPECT_NEAR(field.Sdf(e, Eigen::Vector3d(0.07, 0.07, 0)), 0.07 - t, kTolerance);
  EXPECT_GT(field.Sdf(e, Eigen::Vector3d(a - 0.005, a - 0.005, 0)), 0);
  EXPECT_LT(field.Sdf(e, Eigen::Vector3d(t / 2, a / 2, 0)), 0);
  EXPECT_NEAR(field.Sdf(e, Eigen::Vector3d(t / 2, a / 2, 0)), -t / 2, kTolerance);
}

TEST(CostFieldTest, FarFromAnItemTheValueIsTheBand) {
  testing::Box box;
  box.size = Eigen::Vector3d(0.06, 0.06, 0.06);
  box.X_BS = Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.14, 0, 0.1));
  CostGeometry g = EmptyPod(NominalPod());
  g.items = {box.Mesh()};
  const CostField field(g);
  Rng rng(TestSeed() + 3);
  int checked = 0;
  for (int n = 0; n < TestCount(3000); ++n) {
    const Eigen::Vector3d p(rng.Uniform(-0.1, 0.4), rng.Uniform(-0.2, 0.2),
                            rng.Uniform(-0.1, 0.35));
    if (box.Sdf(p) < kBand + kTolerance) continue;
    ++checked;
    EXPECT_EQ(field.Sdf(CostField::kNumWalls, p), kBand) << p.transpose();
  }
  EXPECT_GT(checked, 500);
}

TEST(CostFieldTest, FlatWallsGivePlaneDistances) {
  const PodGeometry pod = NominalPod();
  const CostField field(EmptyPod(pod));
  ASSERT_EQ(field.num_elements(), CostField::kNumWalls);
  Rng rng(TestSeed() + 4);
  for (int n = 0; n < TestCount(5000); ++n) {
    // Inside the bin, in front of it and beyond its walls (the planes extended).
    const Eigen::Vector3d p(rng.Uniform(-0.15, pod.depth + 0.1),
                            rng.Uniform(-pod.width / 2 - 0.1, pod.width / 2 + 0.1),
                            rng.Uniform(-0.1, pod.height + 0.1));
    const double plane[5] = {pod.width / 2 - p.y(), pod.width / 2 + p.y(), pod.height - p.z(),
                             p.z(), pod.depth - p.x()};
    for (const int e : {kLeft, kRight, kTop, kBack}) {
      EXPECT_NEAR(field.Sdf(e, p), std::min(plane[e], kBand), 1e-6)
          << field.ElementName(e) << " at " << p.transpose();
    }
    // The bottom adds the lip; away from it the floor plane alone.
    const Eigen::Vector3d lip_lo(-pod.lip_thickness, -pod.width / 2, 0);
    const Eigen::Vector3d lip_hi(0, pod.width / 2, pod.lip_height);
    const double to_lip = (lip_lo - p).cwiseMax(p - lip_hi).cwiseMax(0.0).norm();
    if (to_lip > plane[kBottom] + 1e-3 || to_lip > kBand) {
      EXPECT_NEAR(field.Sdf(kBottom, p), std::min(plane[kBottom], kBand), 1e-6) << p.transpose();
    }
  }
}

TEST(CostFieldTest, BottomElementIncludesTheLip) {
  const PodGeometry pod = NominalPod();
  const CostField field(EmptyPod(pod));
  const double t = pod.lip_thickness, h = pod.lip_height;
  // Inside the band, the middle of the lip, and just above and in front of it.
  EXPECT_NEAR(field.Sdf(kBottom, Eigen::Vector3d(-t / 2, 0, h / 2)), -t / 2, kTolerance);
  EXPECT_NEAR(field.Sdf(kBottom, Eigen::Vector3d(-t / 2, 0.05, h + 0.005)), 0.005, kTolerance);
  EXPECT_NEAR(field.Sdf(kBottom, Eigen::Vector3d(-t - 0.004, 0.05, h / 2)), 0.004, kTolerance);
  // Above the lip edge but far from the floor: the lip's corner decides.
  EXPECT_NEAR(field.Sdf(kBottom, Eigen::Vector3d(0.003, 0, h + 0.004)), 0.005, kTolerance);
}

/// A wall with one outward bulge (3 cm, like a worn fabric sag under load) and
/// one inward dent (2 cm), windowed to zero on the sewn edges as sim's are.
TriangleMesh BulgedWall(const PodGeometry& pod, WallFace face, int n) {
  return testing::DisplacedWall(pod, face, n, [](double u, double v) {
    const double window = std::sin(M_PI * u) * std::sin(M_PI * v);
    const double out = 0.03 * std::exp(-((u - 0.35) * (u - 0.35) + (v - 0.6) * (v - 0.6)) / 0.02);
    const double in = 0.02 * std::exp(-((u - 0.7) * (u - 0.7) + (v - 0.3) * (v - 0.3)) / 0.015);
    return window * (out - in);
  });
}

TEST(CostFieldTest, BulgedWallIsZeroOnItsSurfaceAndSignedOnBothSides) {
  const PodGeometry pod = NominalPod();
  constexpr int kNodes = 13;
  for (const int face : {kLeft, kBack, kTop}) {
    CostGeometry g = EmptyPod(pod);
    const TriangleMesh wall = BulgedWall(pod, static_cast<WallFace>(face), kNodes);
    g.walls[face] = wall;
    const CostField field(g);
    Rng rng(TestSeed() + 5 + face);
    for (int n = 0; n < TestCount(2000); ++n) {
      // A random point on a random triangle, and points 4 mm off it on both sides.
      const Eigen::Vector3i& t = wall.triangles[rng.UniformInt(0, wall.triangles.size() - 1)];
      double a = rng.Uniform(), b = rng.Uniform();
      if (a + b > 1) {
        a = 1 - a;
        b = 1 - b;
      }
      const Eigen::Vector3d& A = wall.vertices[t[0]];
      const Eigen::Vector3d& B = wall.vertices[t[1]];
      const Eigen::Vector3d& C = wall.vertices[t[2]];
      const Eigen::Vector3d on = A + a * (B - A) + b * (C - A);
      const Eigen::Vector3d into_bin = (B - A).cross(C - A).normalized();
      EXPECT_NEAR(field.Sdf(face, on), 0, kTolerance) << on.transpose();
      const double off_in = field.Sdf(face, on + 0.004 * into_bin);
      const double off_out = field.Sdf(face, on - 0.004 * into_bin);
      EXPECT_GT(off_in, 0);
      EXPECT_LE(off_in, 0.004 + kTolerance);
      EXPECT_LT(off_out, 0);
      EXPECT_GE(off_out, -0.004 - kTolerance);
    }
  }
}

TEST(CostFieldTest, BulgedWallMatchesABruteForceReference) {
  const PodGeometry pod = NominalPod();
  constexpr int kNodes = 13;
  for (const int face : {kRight, kBack}) {
    CostGeometry g = EmptyPod(pod);
    const auto wall_face = static_cast<WallFace>(face);
    const TriangleMesh wall = BulgedWall(pod, wall_face, kNodes);
    g.walls[face] = wall;
    const CostField field(g);
    Rng rng(TestSeed() + 8 + face);
    const Eigen::AlignedBox3d box = wall.Bounds();
    int checked = 0;
    double worst = 0;
    while (checked < TestCount(3000)) {
      Eigen::Vector3d p;
      for (int a = 0; a < 3; ++a) p[a] = rng.Uniform(box.min()[a] - kBand, box.max()[a] + kBand);
      const double exact = testing::ReferenceWallSdf(wall, pod, wall_face, kNodes, p);
      if (std::abs(exact) >= kBand) continue;
      ++checked;
      const double value = field.Sdf(face, p);
      worst = std::max(worst, std::abs(value - exact));
      if (std::abs(exact) > kTolerance) {
        EXPECT_EQ(value < 0, exact < 0) << p.transpose() << ": " << value << " vs " << exact;
      }
    }
    EXPECT_LE(worst, kTolerance) << field.ElementName(face);
  }
}

TEST(CostFieldTest, SdfAllEqualsSdfElementByElement) {
  const PodGeometry pod = NominalPod();
  CostGeometry g = EmptyPod(pod);
  g.walls[kLeft] = BulgedWall(pod, WallFace::kLeft, 13);
  testing::Box box;
  box.size = Eigen::Vector3d(0.08, 0.06, 0.05);
  box.X_BS = Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.1, 0.05, 0.025));
  testing::Prism prism;
  prism.X_BS = Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.2, -0.06, 0.05));
  testing::LShape l;
  l.X_BS = Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.12, -0.1, 0.15));
  g.items = {box.Mesh(), prism.Mesh(), l.Mesh()};
  const CostField field(g);
  ASSERT_EQ(field.num_elements(), 8);
  Rng rng(TestSeed() + 11);
  std::vector<double> phi(field.num_elements());
  for (int n = 0; n < TestCount(5000); ++n) {
    const Eigen::Vector3d p(rng.Uniform(-0.2, 0.45), rng.Uniform(-0.25, 0.25),
                            rng.Uniform(-0.15, 0.4));
    field.SdfAll(p, phi.data());
    for (int e = 0; e < field.num_elements(); ++e) {
      ASSERT_EQ(phi[e], field.Sdf(e, p)) << field.ElementName(e) << " at " << p.transpose();
    }
  }
}

TEST(CostFieldTest, SdfOrBoundIsSdfBelowThresholdAndALowerBoundAbove) {
  const PodGeometry pod = NominalPod();
  CostGeometry g = EmptyPod(pod);
  g.walls[kLeft] = BulgedWall(pod, WallFace::kLeft, 13);
  testing::Prism prism;
  prism.X_BS = Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.2, -0.06, 0.05));
  testing::LShape l;
  l.X_BS = Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.12, -0.1, 0.15));
  g.items = {prism.Mesh(), l.Mesh()};
  const CostField field(g);
  Rng rng(TestSeed() + 12);
  int bounded = 0;
  for (int n = 0; n < TestCount(5000); ++n) {
    const Eigen::Vector3d p(rng.Uniform(-0.2, 0.45), rng.Uniform(-0.25, 0.25),
                            rng.Uniform(-0.15, 0.4));
    const double threshold = rng.Uniform(-0.01, 0.05);
    for (int e = 0; e < field.num_elements(); ++e) {
      const double exact = field.Sdf(e, p), answer = field.SdfOrBound(e, p, threshold);
      if (answer < threshold) {
        ASSERT_EQ(answer, exact) << field.ElementName(e) << " at " << p.transpose();
      } else {
        ASSERT_LE(answer, exact) << field.ElementName(e) << " at " << p.transpose();
        bounded += answer != exact;
      }
    }
  }
  EXPECT_GT(bounded, 0);  // the corner bound was used somewhere
}

TEST(CostFieldTest, NamesElementsAndAveragesItemCentroids) {
  CostGeometry g = EmptyPod(NominalPod());
  testing::Box a, b;
  a.size = b.size = Eigen::Vector3d(0.04, 0.04, 0.04);
  a.X_BS = Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.10, 0.05, 0.02));
  Rng rng(TestSeed());
  b.X_BS = Pose(RandomRotation(rng), Eigen::Vector3d(0.20, -0.05, 0.1));
  g.items = {a.Mesh(), b.Mesh()};
  const CostField field(g);
  ASSERT_EQ(field.num_elements(), 7);
  const char* names[] = {"left", "right", "top", "bottom", "back", "item 0", "item 1"};
  for (int e = 0; e < 7; ++e) EXPECT_EQ(field.ElementName(e), names[e]);
  EXPECT_NEAR(field.mean_item_x(), 0.15, 1e-9);
  EXPECT_EQ(CostField(EmptyPod(NominalPod())).mean_item_x(), 0);
}

TEST(CostFieldTest, MovedFieldKeepsItsValues) {
  CostGeometry g = EmptyPod(NominalPod());
  testing::Box box;
  box.size = Eigen::Vector3d(0.05, 0.05, 0.05);
  box.X_BS = Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.1, 0, 0.025));
  g.items = {box.Mesh()};
  CostField field(g);
  const Eigen::Vector3d p(0.1, 0.04, 0.03);
  const double before = field.Sdf(CostField::kNumWalls, p);
  CostField moved(std::move(field));
  EXPECT_EQ(moved.Sdf(CostField::kNumWalls, p), before);
  EXPECT_NEAR(before, 0.015, kTolerance);
}

/// Three randomly rotated boxes in an empty pod, for the narrow-band fields.
struct BoxScene {
  CostGeometry geometry;
  std::vector<testing::Box> boxes;
};

/// Box i measures `base` + (2 i, 0, -2 i) cm.
BoxScene ThreeRotatedBoxes(Rng& rng, const Eigen::Vector3d& base) {
  BoxScene scene{EmptyPod(NominalPod()), std::vector<testing::Box>(3)};
  const Eigen::Vector3d centres[3] = {{0.08, -0.07, 0.05}, {0.16, 0.05, 0.06}, {0.22, -0.01, 0.1}};
  for (int i = 0; i < 3; ++i) {
    scene.boxes[i].size = base + Eigen::Vector3d(0.02 * i, 0, -0.02 * i);
    scene.boxes[i].X_BS = Pose(RandomRotation(rng), centres[i]);
    scene.geometry.items.push_back(scene.boxes[i].Mesh());
  }
  return scene;
}

/// Item distances of `field` (items exact within `band`): exact within the
/// band, the band beyond it; the probes must reach the items' margins.
void ExpectItemDistancesWithinBand(const CostField& field, const BoxScene& scene, double band,
                                   Rng& rng) {
  int near = 0;
  for (int n = 0; n < TestCount(3000); ++n) {
    const Eigen::Vector3d p(rng.Uniform(0.0, 0.3), rng.Uniform(-0.13, 0.13),
                            rng.Uniform(0.0, 0.25));
    for (int i = 0; i < 3; ++i) {
      const double exact = scene.boxes[i].Sdf(p);
      const double value = field.Sdf(CostField::kNumWalls + i, p);
      if (exact < band - kTolerance) {
        EXPECT_NEAR(value, exact, kTolerance) << p.transpose();
        near += exact < 0.01;
      } else if (exact > band + kTolerance) {
        EXPECT_EQ(value, band) << p.transpose();
      }
    }
  }
  EXPECT_GT(near, 100) << "the test should probe the margins";
}

/// Random straight blades through the boxes' pod.
BladePlacement RandomBlade(Rng& rng) {
  return StraightPlacement(-0.02, rng.Uniform(-0.12, 0.12), rng.Uniform(0.03, 0.2),
                           rng.Uniform(-M_PI / 2, M_PI / 2), rng.Uniform(0.02, 0.3));
}

TEST(CostFieldTest, NarrowItemBandKeepsItemDistancesAndCosts) {
  constexpr double kItemBand = 0.02;
  Rng rng(TestSeed() + 7);
  const BoxScene scene = ThreeRotatedBoxes(rng, Eigen::Vector3d(0.06, 0.05, 0.1));
  const CostGeometry& g = scene.geometry;
  const CostField full(g), narrow(g, kItemBand);
  ExpectItemDistancesWithinBand(narrow, scene, kItemBand, rng);
  // Costs of blades through the scene, for every strategy.
  BladeSpec blade;
  int costly = 0;
  for (int n = 0; n < TestCount(600); ++n) {
    const BladePlacement p = RandomBlade(rng);
    for (const Strategy s : {Strategy::kDirect, Strategy::kCorner, Strategy::kWall}) {
      const CostBreakdown a = EvaluateCost(full, blade, p, s);
      const CostBreakdown b = EvaluateCost(narrow, blade, p, s);
      EXPECT_NEAR(a.total, b.total, 0.1) << "placement " << n;
      EXPECT_EQ(a.violation, b.violation) << "placement " << n;
      costly += a.collision > 0.5;
    }
  }
  EXPECT_GT(costly, 100) << "the blades should meet the items";
  EXPECT_THROW(CostField(g, 0.005), std::invalid_argument);
  EXPECT_THROW(CostField(g, 0.1), std::invalid_argument);
}

TEST(CostFieldTest, CoarseGridKeepsDistancesAndCostTotalIsEvaluateCostsTotal) {
  constexpr double kItemBand = 0.02, kSpacing = 0.024;
  Rng rng(TestSeed() + 11);
  const BoxScene scene = ThreeRotatedBoxes(rng, Eigen::Vector3d(0.05, 0.04, 0.09));
  const CostGeometry& g = scene.geometry;
  const CostField full(g), coarse(g, kItemBand, kSpacing, kSpacing);
  // The coarse cells that interpolate worse than the tolerance are answered exactly.
  ExpectItemDistancesWithinBand(coarse, scene, kItemBand, rng);
  // CostTotal is EvaluateCost's total bit for bit on every field; the coarse
  // field's costs are the full one's to the contract.
  BladeSpec blade;
  int costly = 0, clear = 0;
  for (int n = 0; n < TestCount(600); ++n) {
    const BladePlacement p = RandomBlade(rng);
    for (const Strategy s : {Strategy::kDirect, Strategy::kCorner, Strategy::kWall}) {
      const CostBreakdown a = EvaluateCost(full, blade, p, s);
      const CostBreakdown b = EvaluateCost(coarse, blade, p, s);
      EXPECT_EQ(CostTotal(full, blade, p, s), a.total) << "placement " << n;
      EXPECT_EQ(CostTotal(coarse, blade, p, s), b.total) << "placement " << n;
      EXPECT_NEAR(a.total, b.total, 0.1) << "placement " << n;
      EXPECT_EQ(a.violation, b.violation) << "placement " << n;
      costly += a.collision > 0.5;
      clear += a.collision == 0;
    }
  }
  EXPECT_GT(costly, 100) << "the blades should meet the items";
  EXPECT_GT(clear, 50) << "some blades should clear every element";
  EXPECT_THROW(CostField(g, kItemBand, 0.002, kSpacing), std::invalid_argument);
  EXPECT_THROW(CostField(g, kItemBand, 0.05, kSpacing), std::invalid_argument);
  EXPECT_THROW(CostField(g, kItemBand, kSpacing, 0.05), std::invalid_argument);
}

}  // namespace
}  // namespace stowsim::validator
