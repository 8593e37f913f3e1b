// Wall fitting against the simulator's settled fabric walls, and on synthetic
// clouds whose answer is known exactly.
//
// Error measure: per node, |fitted - true| along the face's outward normal (the
// simulator displaces its wall nodes along that normal only, so node k of a fit
// and of scene.walls[f] share their in-plane position). "Observed" nodes are
// those the fit reports as observed (interior, support >= min_support); the
// nominal plane's error at the same nodes is the baseline to beat. The scene
// statistics are printed so that a change in accuracy shows in the log.
#include "perception/wall_fit.h"
#include "tests/perception/testing/rendered_scene.h"
#include "tests/testing/nominal_pod.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "perception/reconstruct.h"
#include "perception/segmentation.h"
#include "sim/scene.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"

namespace stowsim::perception {
namespace {

using stowsim::testing::NominalPod;
using testing::MakeObservation;
using testing::Render;
using testing::RenderedScene;

using ::testing::HasSubstr;

int GridSize(const TriangleMesh& wall) {
  return static_cast<int>(std::lround(std::sqrt(static_cast<double>(wall.vertices.size()))));
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

double Rms(const std::vector<double>& v) {
  double sum = 0;
  for (const double x : v) sum += x * x;
  return std::sqrt(sum / std::max<size_t>(v.size(), 1));
}

double FractionWithin(const std::vector<double>& v, double limit) {
  return static_cast<double>(
             std::count_if(v.begin(), v.end(), [&](double x) { return x <= limit; })) /
         std::max<size_t>(v.size(), 1);
}

std::string Mm(double metres) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f mm", metres * 1e3);
  return text;
}

std::string Summary(const std::vector<double>& v) {
  return "median " + Mm(Quantile(v, 0.5)) + ", p90 " + Mm(Quantile(v, 0.9)) + ", max " +
         Mm(Quantile(v, 1.0)) + ", rms " + Mm(Rms(v));
}

/// Signed displacement of node k of `wall` from the nominal plane.
double Displacement(const TriangleMesh& wall, const TriangleMesh& nominal, WallFace face,
                    size_t k) {
  return (wall.vertices[k] - nominal.vertices[k]).dot(PodGeometry::OutwardNormal(face));
}

/// Per-node errors of a fit on its observed nodes, and of the nominal plane there.
struct NodeErrors {
  std::vector<double> fit, nominal;
  void Add(const NodeErrors& o) {
    fit.insert(fit.end(), o.fit.begin(), o.fit.end());
    nominal.insert(nominal.end(), o.nominal.begin(), o.nominal.end());
  }
};

NodeErrors ObservedNodeErrors(const std::array<WallFaceFit, kNumWallFaces>& fits,
                              const sim::Scene& scene) {
  NodeErrors e;
  for (int f = 0; f < kNumWallFaces; ++f) {
    const auto face = static_cast<WallFace>(f);
    const TriangleMesh nominal = scene.pod.NominalWall(face, GridSize(scene.walls[f]));
    for (size_t k = 0; k < nominal.vertices.size(); ++k) {
      if (!fits[f].observed[k]) continue;
      const double truth = Displacement(scene.walls[f], nominal, face, k);
      e.fit.push_back(std::abs(Displacement(fits[f].mesh, nominal, face, k) - truth));
      e.nominal.push_back(std::abs(truth));
    }
  }
  return e;
}

constexpr uint64_t kSeeds[] = {1, 2, 3, 4, 5, 6};

NodeErrors FitFamily(const std::string& family, bool noisy, const MaskNoise& mask_noise = {},
                     int guard_px = 0) {
  NodeErrors all;
  for (const uint64_t seed : kSeeds) {
    const RenderedScene r = Render(family, seed, noisy);
    Observation obs = MakeObservation(r);
    obs.mask = GuardWallBoundaries(ApplyMaskNoise(obs.mask, mask_noise, seed), guard_px);
    const int n = GridSize(r.scene.walls[0]);
    all.Add(ObservedNodeErrors(FitWallsDetailed(BackProject(obs), r.scene.pod, n), r.scene));
  }
  std::cout << family << (noisy ? ", depth noise" : ", noise-free")
            << (mask_noise.boundary_px > 0 ? ", mask noise" : "")
            << (guard_px > 0 ? ", guard " + std::to_string(guard_px) + " px" : "") << ", "
            << all.fit.size() << " observed nodes over " << std::size(kSeeds)
            << " scenes:\n  fit     " << Summary(all.fit) << ", within 5 mm "
            << 100 * FractionWithin(all.fit, 0.005) << " %\n  nominal " << Summary(all.nominal)
            << "\n";
  return all;
}

// --- Scenes with strongly bulging walls -------------------------------------------------

TEST(FitWallsSceneTest, FollowsDeformedWallsWhereObservedNoiseFree) {
  const NodeErrors e = FitFamily("deformed", /*noisy=*/false);
  ASSERT_GT(e.fit.size(), 500u);
  EXPECT_GE(FractionWithin(e.fit, 0.005), 0.9) << "max " << Mm(Quantile(e.fit, 1.0));
  EXPECT_LT(Rms(e.fit), 0.2 * Rms(e.nominal)) << "the fit must beat the nominal plane";
  EXPECT_LT(Quantile(e.fit, 0.9), Quantile(e.nominal, 0.9));
}

TEST(FitWallsSceneTest, FollowsDeformedWallsWithDepthNoise) {
  const NodeErrors e = FitFamily("deformed", /*noisy=*/true);
  ASSERT_GT(e.fit.size(), 500u);
  EXPECT_LE(Quantile(e.fit, 0.5), 0.005);
  EXPECT_GE(FractionWithin(e.fit, 0.005), 0.9);
  EXPECT_LT(Rms(e.fit), 0.2 * Rms(e.nominal));
}

MaskNoise SegmenterNoise() {
  MaskNoise noise;
  noise.boundary_px = 3;
  noise.merge_probability = 0.3;
  noise.split_probability = 0.3;
  return noise;
}

TEST(FitWallsSceneTest, ToleratesAnImperfectSegmentation) {
  // Object outlines off by up to 3 px, some objects merged or split: object
  // pixels next to walls become wall points. The association checks and the
  // robust loss absorb most of it; where an object's mislabelled face is all a
  // node sees (e.g. an item top on the floor) the node follows it.
  const NodeErrors e = FitFamily("deformed", /*noisy=*/true, SegmenterNoise());
  ASSERT_GT(e.fit.size(), 500u);
  EXPECT_LE(Quantile(e.fit, 0.5), 0.005);
  EXPECT_GE(FractionWithin(e.fit, 0.005), 0.95);
}

TEST(FitWallsSceneTest, AGuardBandAroundObjectsRemovesSegmentationErrors) {
  // GuardWallBoundaries with a band wider than the outline error drops the
  // mislabelled wall points before the fit.
  const NodeErrors e = FitFamily("deformed", /*noisy=*/true, SegmenterNoise(), /*guard_px=*/4);
  ASSERT_GT(e.fit.size(), 500u);
  EXPECT_GE(FractionWithin(e.fit, 0.005), 0.99);
  EXPECT_LE(Quantile(e.fit, 0.5), 0.001);
}

class FitWallsFamilyTest : public ::testing::TestWithParam<std::string> {};

TEST_P(FitWallsFamilyTest, BeatsTheNominalPlaneWithDepthNoise) {
  const NodeErrors e = FitFamily(GetParam(), /*noisy=*/true);
  ASSERT_GT(e.fit.size(), 200u);
  EXPECT_GE(FractionWithin(e.fit, 0.005), 0.9);
  EXPECT_LE(Rms(e.fit), Rms(e.nominal) + 1e-4);
}

INSTANTIATE_TEST_SUITE_P(Families, FitWallsFamilyTest,
                         ::testing::Values("default", "sparse", "high_clutter", "test_shift"));

TEST(FitWallsSceneTest, NodesWithoutNearbyPointsStayOnTheNominalPlane) {
  const RenderedScene r = Render("deformed", 2, /*noisy=*/true);
  const PointCloud cloud = BackProject(MakeObservation(r));
  // The grid perception fits (finer than the simulator's 7-node walls, so
  // there are interior nodes to hold).
  const int n = ReconstructOptions{}.wall_nodes;
  const WallFitOptions options;
  const auto fits = FitWallsDetailed(cloud, r.scene.pod, n, options);
  int unobserved = 0, interior_unobserved = 0;
  for (int f = 0; f < kNumWallFaces; ++f) {
    const auto face = static_cast<WallFace>(f);
    const TriangleMesh nominal = r.scene.pod.NominalWall(face, n);
    // Nodes with no point of this face's id within support_radius spacings
    // (a superset of the accepted points), computed independently of the fit.
    const Eigen::Vector3d o = nominal.vertices[0];
    const Eigen::Vector3d eu = nominal.vertices[n - 1] - o;
    const Eigen::Vector3d ev = nominal.vertices[(n - 1) * n] - o;
    std::vector<bool> near(n * n, false);
    for (size_t p = 0; p < cloud.size(); ++p) {
      if (cloud.id[p] != WallMaskId(face)) continue;
      const double x = std::clamp((cloud.p_B[p] - o).dot(eu) / eu.squaredNorm(), 0.0, 1.0);
      const double y = std::clamp((cloud.p_B[p] - o).dot(ev) / ev.squaredNorm(), 0.0, 1.0);
      for (int k = 0; k < n * n; ++k) {
        const double dx = x * (n - 1) - k % n, dy = y * (n - 1) - k / n;
        if (dx * dx + dy * dy <= options.support_radius * options.support_radius) near[k] = true;
      }
    }
    for (int k = 0; k < n * n; ++k) {
      const int i = k % n, j = k / n;
      const bool border = i == 0 || j == 0 || i == n - 1 || j == n - 1;
      if (near[k] && !border) continue;
      ++unobserved;
      interior_unobserved += !border;
      EXPECT_TRUE(fits[f].fixed[k]);
      EXPECT_FALSE(fits[f].observed[k]);
      EXPECT_EQ(fits[f].displacement[k], 0.0);
      EXPECT_EQ(fits[f].mesh.vertices[k], nominal.vertices[k])
          << Name(face) << " node (" << i << ", " << j << ")";
    }
  }
  // The bottom wall behind the lip and regions behind items are never seen.
  EXPECT_GT(interior_unobserved, 5);
  std::cout << unobserved << " nodes held on the nominal plane, " << interior_unobserved
            << " of them interior\n";
}

TEST(FitWallsSceneTest, WithoutWallPointsEveryWallIsNominal) {
  const RenderedScene r = Render("deformed", 3, /*noisy=*/false);
  PointCloud cloud = BackProject(MakeObservation(r));
  // Relabel every wall point as an object: object points are never wall points.
  for (uint8_t& id : cloud.id) {
    if (id >= 1 && id <= kNumWallFaces) id = kFirstItemId;
  }
  const int n = GridSize(r.scene.walls[0]);
  const auto walls = FitWalls(cloud, r.scene.pod, n);
  for (int f = 0; f < kNumWallFaces; ++f) {
    const TriangleMesh nominal = r.scene.pod.NominalWall(static_cast<WallFace>(f), n);
    EXPECT_EQ(walls[f].vertices, nominal.vertices);
  }
}

TEST(FitWallsSceneTest, MirroredViewGivesTheMirroredWalls) {
  // Mirror the world in y: flip depth and mask left-right, swap the left and
  // right wall ids, mirror the camera (X_BC' = M_B X_BC M_C with M_B = diag(1,
  // -1, 1), M_C = diag(-1, 1, 1), cx' = width - 1 - cx). The pod is symmetric.
  const RenderedScene r = Render("deformed", 4, /*noisy=*/true);
  const Observation obs = MakeObservation(r);
  Observation mirrored = obs;
  mirrored.depth = cv::Mat();  // fresh buffers: the copied headers share obs's pixels
  mirrored.mask = cv::Mat();
  cv::flip(obs.depth, mirrored.depth, 1);
  cv::flip(obs.mask, mirrored.mask, 1);
  const uint8_t left = WallMaskId(WallFace::kLeft), right = WallMaskId(WallFace::kRight);
  for (auto it = mirrored.mask.begin<uint8_t>(); it != mirrored.mask.end<uint8_t>(); ++it) {
    if (*it == left) {
      *it = right;
    } else if (*it == right) {
      *it = left;
    }
  }
  mirrored.intrinsics.cx = obs.intrinsics.width - 1 - obs.intrinsics.cx;
  const Eigen::Matrix3d M_B = Eigen::Vector3d(1, -1, 1).asDiagonal();
  const Eigen::Matrix3d M_C = Eigen::Vector3d(-1, 1, 1).asDiagonal();
  mirrored.X_BC.linear() = M_B * obs.X_BC.linear() * M_C;
  mirrored.X_BC.translation() = M_B * obs.X_BC.translation();

  const int n = ReconstructOptions{}.wall_nodes;  // the grid perception fits
  const auto fits = FitWallsDetailed(BackProject(obs), obs.pod, n);
  const auto mirror_fits = FitWallsDetailed(BackProject(mirrored), obs.pod, n);
  // Face and node that each node maps to under the mirror.
  const auto image = [n](WallFace face, int i, int j) -> std::pair<WallFace, int> {
    switch (face) {
      case WallFace::kLeft:
        return {WallFace::kRight, j * n + i};
      case WallFace::kRight:
        return {WallFace::kLeft, j * n + i};
      case WallFace::kTop:
      case WallFace::kBottom:
        return {face, (n - 1 - j) * n + i};  // v runs along +y
      case WallFace::kBack:
        return {face, j * n + (n - 1 - i)};  // u runs along +y
    }
    return {face, 0};
  };
  std::vector<double> side, other;
  for (int f = 0; f < kNumWallFaces; ++f) {
    const auto face = static_cast<WallFace>(f);
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const auto [mf, mk] = image(face, i, j);
        const int k = j * n + i;
        const WallFaceFit& a = fits[f];
        const WallFaceFit& b = mirror_fits[static_cast<int>(mf)];
        EXPECT_EQ(a.fixed[k], b.fixed[mk]);
        if (!a.observed[k]) continue;
        const double diff = std::abs(a.displacement[k] - b.displacement[mk]);
        (face == WallFace::kLeft || face == WallFace::kRight ? side : other).push_back(diff);
      }
    }
  }
  std::cout << "mirror: side walls " << Summary(side) << "; top, bottom, back " << Summary(other)
            << "\n";
  // Side walls map onto the same triangulation: equal up to summation order.
  EXPECT_LE(Quantile(side, 1.0), 1e-9);
  // Elsewhere the mirror flips the cells' diagonals, so the piecewise-linear
  // model differs slightly.
  EXPECT_LE(Quantile(other, 0.5), 2e-4);
  EXPECT_LE(Quantile(other, 0.9), 1e-3);
}

TEST(FitWallsSceneTest, TakesAFewMilliseconds) {
  // Reported, not asserted (DESIGN.md §8: no wall-clock thresholds in unit tests).
  const RenderedScene r = Render("deformed", 1, /*noisy=*/true);
  const PointCloud cloud = BackProject(MakeObservation(r));
  const int n = GridSize(r.scene.walls[0]);
  std::vector<double> ms;
  for (int i = 0; i < 10; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto walls = FitWalls(cloud, r.scene.pod, n);
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    ASSERT_EQ(walls[0].vertices.size(), static_cast<size_t>(n * n));
  }
  std::sort(ms.begin(), ms.end());
  std::cout << "FitWalls (" << cloud.size() << " points, " << n << "x" << n << " nodes): min "
            << ms.front() << " ms, median " << ms[ms.size() / 2] << " ms\n";
  RecordProperty("median_ms", std::to_string(ms[ms.size() / 2]));
}

// --- Synthetic clouds ----------------------------------------------------------------

/// Points sampled on a regular in-plane lattice of `wall` (a displaced
/// NominalWall grid), with the face's id and its inward normal, where `keep`
/// (in-plane fractions u, v in [0, 1]) says so.
template <typename Keep>
PointCloud SampleWall(const TriangleMesh& wall, WallFace face, int n, int per_side, Keep keep) {
  PointCloud cloud;
  for (size_t t = 0; t < wall.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = wall.triangles[t];
    for (int a = 0; a < per_side; ++a) {
      for (int b = 0; a + b < per_side; ++b) {
        const double wa = (a + 1.0 / 3) / per_side, wb = (b + 1.0 / 3) / per_side;
        const Eigen::Vector3d p = (1 - wa - wb) * wall.vertices[tri[0]] +
                                  wa * wall.vertices[tri[1]] + wb * wall.vertices[tri[2]];
        const int i0 = tri[0] % n, j0 = tri[0] / n;
        const double u = ((1 - wa - wb) * i0 + wa * (tri[1] % n) + wb * (tri[2] % n)) / (n - 1);
        const double v = ((1 - wa - wb) * j0 + wa * (tri[1] / n) + wb * (tri[2] / n)) / (n - 1);
        if (!keep(u, v)) continue;
        cloud.p_B.push_back(p);
        cloud.n_B.push_back(-PodGeometry::OutwardNormal(face));
        cloud.id.push_back(static_cast<uint8_t>(WallMaskId(face)));
        cloud.pixel.push_back(static_cast<int>(cloud.pixel.size()));
      }
    }
  }
  return cloud;
}

/// The back wall with a smooth 3 cm outward bulge, zero on the border.
TriangleMesh BulgedBackWall(const PodGeometry& pod, int n) {
  TriangleMesh wall = pod.NominalWall(WallFace::kBack, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double u = static_cast<double>(i) / (n - 1), v = static_cast<double>(j) / (n - 1);
      wall.vertices[j * n + i].x() += 0.03 * std::sin(M_PI * u) * std::sin(M_PI * v);
    }
  }
  return wall;
}

TEST(FitWallsTest, RecoversAPiecewiseLinearWallExactly) {
  const PodGeometry pod = NominalPod();
  const int n = 13;
  const TriangleMesh truth = BulgedBackWall(pod, n);
  const PointCloud cloud =
      SampleWall(truth, WallFace::kBack, n, 6, [](double, double) { return true; });
  const auto fits = FitWallsDetailed(cloud, pod, n);
  const WallFaceFit& back = fits[static_cast<int>(WallFace::kBack)];
  double worst = 0;
  for (int k = 0; k < n * n; ++k) {
    worst = std::max(worst, (back.mesh.vertices[k] - truth.vertices[k]).norm());
  }
  // The fitted surface has the truth's own form; only the weak membrane term biases it.
  EXPECT_LT(worst, 2e-4);
}

TEST(FitWallsTest, KeepsTheNominalTopology) {
  const PodGeometry pod = NominalPod();
  for (const int n : {2, 7, 13, 15}) {
    const TriangleMesh truth = BulgedBackWall(pod, n);
    const auto walls = FitWalls(
        SampleWall(truth, WallFace::kBack, n, 3, [](double, double) { return true; }), pod, n);
    for (int f = 0; f < kNumWallFaces; ++f) {
      const TriangleMesh nominal = pod.NominalWall(static_cast<WallFace>(f), n);
      EXPECT_EQ(walls[f].triangles, nominal.triangles) << "n = " << n;
      ASSERT_EQ(walls[f].vertices.size(), nominal.vertices.size());
      // Vertices move along the face normal only.
      const Eigen::Vector3d normal = PodGeometry::OutwardNormal(static_cast<WallFace>(f));
      for (size_t k = 0; k < nominal.vertices.size(); ++k) {
        const Eigen::Vector3d d = walls[f].vertices[k] - nominal.vertices[k];
        EXPECT_LT((d - d.dot(normal) * normal).norm(), 1e-12);
      }
    }
  }
}

TEST(FitWallsTest, AnUnseenHalfStaysNominalAndBlendsIn) {
  const PodGeometry pod = NominalPod();
  const int n = 13;
  const TriangleMesh truth = BulgedBackWall(pod, n);
  // Only u < 0.5 is seen.
  const PointCloud cloud =
      SampleWall(truth, WallFace::kBack, n, 6, [](double u, double) { return u < 0.5; });
  const WallFaceFit back = FitWallsDetailed(cloud, pod, n)[static_cast<int>(WallFace::kBack)];
  for (int j = 1; j < n - 1; ++j) {
    for (int i = 1; i < n - 1; ++i) {
      const int k = j * n + i;
      const double u = static_cast<double>(i) / (n - 1);
      if (u <= 0.4) {
        EXPECT_NEAR(back.displacement[k], truth.vertices[k].x() - pod.depth, 1e-3);
        EXPECT_TRUE(back.observed[k]);
      }
      if (u >= 0.5 + 1.5 / (n - 1) + 1e-9) {
        // Farther than support_radius = 1.5 spacings from every point.
        EXPECT_TRUE(back.fixed[k]);
        EXPECT_EQ(back.displacement[k], 0.0);
      }
    }
  }
  // In between, the fit falls monotonically toward the nominal plane.
  const int j = (n - 1) / 2;
  for (int i = (n - 1) / 2; i + 1 < n; ++i) {
    EXPECT_GE(back.displacement[j * n + i] + 1e-9, back.displacement[j * n + i + 1]);
  }
}

TEST(FitWallsTest, DropsPointsFarFromThePlaneOrFacingAway) {
  const PodGeometry pod = NominalPod();
  const int n = 13;
  PointCloud cloud = SampleWall(pod.NominalWall(WallFace::kBack, n), WallFace::kBack, n, 3,
                                [](double, double) { return true; });
  const size_t wall_points = cloud.size();
  // A slab of back-wall-labelled points 8 cm in front of the wall (beyond
  // max_deviation), and one 2 cm in front whose normals lie in the wall plane.
  for (int a = 0; a < 50; ++a) {
    for (int b = 0; b < 50; ++b) {
      const Eigen::Vector3d p(pod.depth, -0.05 + 0.002 * a, 0.08 + 0.002 * b);
      cloud.p_B.push_back(p - Eigen::Vector3d(0.08, 0, 0));
      cloud.n_B.push_back(-Eigen::Vector3d::UnitX());
      cloud.p_B.push_back(p - Eigen::Vector3d(0.02, 0, 0));
      cloud.n_B.push_back(Eigen::Vector3d::UnitZ());
      for (int c = 0; c < 2; ++c) {
        cloud.id.push_back(static_cast<uint8_t>(WallMaskId(WallFace::kBack)));
        cloud.pixel.push_back(0);
      }
    }
  }
  const WallFaceFit back = FitWallsDetailed(cloud, pod, n)[static_cast<int>(WallFace::kBack)];
  EXPECT_EQ(back.accepted_points, static_cast<int>(wall_points));
  EXPECT_EQ(back.rejected_points, 5000);
  for (const double d : back.displacement) EXPECT_NEAR(d, 0.0, 1e-9);
}

TEST(FitWallsTest, OutliersWithinTheBandAreDownWeighted) {
  const PodGeometry pod = NominalPod();
  const int n = 13;
  const TriangleMesh truth = BulgedBackWall(pod, n);
  PointCloud cloud = SampleWall(truth, WallFace::kBack, n, 4, [](double, double) { return true; });
  // 10 % of the points (every 10th) displaced 4 cm into the bin: a mislabelled object face.
  for (size_t p = 0; p < cloud.size(); p += 10) cloud.p_B[p].x() -= 0.04;
  const WallFaceFit back = FitWallsDetailed(cloud, pod, n)[static_cast<int>(WallFace::kBack)];
  double worst = 0;
  for (int k = 0; k < n * n; ++k) {
    worst = std::max(worst, std::abs(back.mesh.vertices[k].x() - truth.vertices[k].x()));
  }
  // Plain least squares would be off by ~4 mm (10 % of 4 cm); Huber gets within 1 mm.
  EXPECT_LT(worst, 1e-3);
}

TEST(FitWallsTest, RefusesBadArguments) {
  const PodGeometry pod = NominalPod();
  WallFitOptions options;
  options.max_deviation = -1;
  EXPECT_EQ(CheckWallFitOptions(options).Message(), "max_deviation = -1, must be > 0");
  EXPECT_THAT([&] { FitWalls(PointCloud{}, pod, 13, options); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("max_deviation = -1, must be > 0")));
  options = {};
  options.min_normal_cos = std::nan("");
  EXPECT_THAT(CheckWallFitOptions(options).Message(), HasSubstr("min_normal_cos = nan"));
  EXPECT_TRUE(CheckWallFitOptions(WallFitOptions{}).ok());
  EXPECT_THROW(FitWalls(PointCloud{}, pod, 1), std::invalid_argument);
  PointCloud broken;
  broken.p_B.emplace_back(0, 0, 0);
  EXPECT_THROW(FitWalls(broken, pod, 13), std::invalid_argument);
}

}  // namespace
}  // namespace stowsim::perception
