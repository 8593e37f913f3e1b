// Property tests of generated scenes, over many seeds per shipped family.
//
// Invariants, each checked on the scene as exported (scene.json round trip),
// with measurements independent of the generator's own acceptance checks:
//  - every item lies inside the pod: leaning out of the opening by at most
//    2 cm, above the floor, below the top, within the (possibly bulged) walls;
//  - no item penetrates another item by more than 2 mm (Bullet GJK/EPA on the
//    exported meshes' hulls, zero margin);
//  - no item vertex lies more than 2 mm beyond a wall surface (exact closest
//    point on the wall triangles, signed by the face normal) or below the floor;
//  - high_clutter scenes have GCU > 0.5 (recomputed from item meshes) and are
//    cluttered like a stowed pod: median >= 12 items, >= 25 % of scenes with
//    >= 18, >= 5 item families per scene on average, items standing, leaning
//    and lying;
//  - deformed scenes have a wall node >= 2 cm from its nominal plane;
//  - a family's physics rejection rate stays below 50 % (high_clutter's packings
//    below 50 % GCU are resampled before any physics and not counted).
// STOWSIM_TEST_SEEDS (default 50) and STOWSIM_TEST_SEED_BASE (default 1000)
// set the seeds, so a failure can be replayed.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>

#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpa2.h>
#include <gtest/gtest.h>

#include "io/scene_io.h"
#include "sim/item_pose.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"
#include "tests/testing/closest_point.h"

namespace stowsim::sim {
namespace {

using stowsim::testing::ClosestOnTriangle;

int EnvInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::atoi(v) : fallback;
}

/// How far p lies beyond the wall surface (> 0 outside the bin), or -inf if the
/// wall is far away. The wall's triangles face into the bin.
double BeyondWall(const Eigen::Vector3d& p, const TriangleMesh& wall) {
  double best_d2 = 1e9, signed_dist = -1e9;
  for (const auto& t : wall.triangles) {
    const Eigen::Vector3d& a = wall.vertices[t[0]];
    const Eigen::Vector3d& b = wall.vertices[t[1]];
    const Eigen::Vector3d& c = wall.vertices[t[2]];
    const Eigen::Vector3d q = ClosestOnTriangle(p, a, b, c);
    const double d2 = (p - q).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      const Eigen::Vector3d inward = (b - a).cross(c - a).normalized();
      signed_dist = -(p - q).dot(inward);
    }
  }
  return signed_dist;
}

double PairPenetration(const TriangleMesh& a, const TriangleMesh& b) {
  btConvexHullShape ha, hb;
  for (const auto& v : a.vertices) ha.addPoint(btVector3(v.x(), v.y(), v.z()), false);
  for (const auto& v : b.vertices) hb.addPoint(btVector3(v.x(), v.y(), v.z()), false);
  ha.recalcLocalAabb();
  hb.recalcLocalAabb();
  ha.setMargin(0);
  hb.setMargin(0);
  btTransform identity;
  identity.setIdentity();
  btGjkEpaSolver2::sResults result;
  if (!btGjkEpaSolver2::Penetration(&ha, identity, &hb, identity, btVector3(0, 0, 1), result))
    return 0;
  return -result.distance;  // distance < 0 when penetrating
}

struct FamilyStats {
  int scenes = 0;
  int physics_rejections = 0;
  std::vector<double> items;
  double families = 0;
  int standing = 0, leaning = 0, lying = 0;
};

void CheckFamily(const std::string& family) {
  const SceneConfig config =
      LoadSceneConfig(std::string(STOWSIM_SOURCE_ROOT) + "/scenes/" + family + ".yaml");
  const int seeds = EnvInt("STOWSIM_TEST_SEEDS", 50);
  const int base = EnvInt("STOWSIM_TEST_SEED_BASE", 1000);
  FamilyStats stats;
  for (int seed = base; seed < base + seeds; ++seed) {
    SCOPED_TRACE(family + " seed " + std::to_string(seed));
    const Scene generated = GenerateScene(config, seed);
    const Scene scene = io::SceneFromJson(io::SceneToJson(generated), "round trip");
    ++stats.scenes;
    for (const auto& [reason, count] : generated.rejections.by_reason) {
      if (reason != "gcu outside range") stats.physics_rejections += count;
    }
    stats.items.push_back(static_cast<double>(scene.items.size()));
    std::set<std::string> families;
    for (const SceneItem& item : scene.items) {
      families.insert(item.family);
      switch (PoseOf(item)) {
        case ItemPose::kStanding:
          ++stats.standing;
          break;
        case ItemPose::kLeaning:
          ++stats.leaning;
          break;
        case ItemPose::kLying:
          ++stats.lying;
          break;
      }
    }
    stats.families += static_cast<double>(families.size());
    const PodGeometry& pod = scene.pod;

    std::vector<TriangleMesh> items;
    double volume = 0;
    for (const SceneItem& item : scene.items) {
      items.push_back(item.MeshInB());
      volume += items.back().Volume();
    }
    double bulge = 0;
    for (int f = 0; f < kNumWallFaces; ++f) {
      const Eigen::Vector3d n = PodGeometry::OutwardNormal(static_cast<WallFace>(f));
      const TriangleMesh nominal = pod.NominalWall(static_cast<WallFace>(f), config.wall_nodes);
      for (size_t k = 0; k < nominal.vertices.size(); ++k) {
        bulge =
            std::max(bulge, std::abs((scene.walls[f].vertices[k] - nominal.vertices[k]).dot(n)));
      }
    }
    for (size_t i = 0; i < items.size(); ++i) {
      const Eigen::AlignedBox3d box = items[i].Bounds();
      EXPECT_GE(box.min().x(), -0.02) << "item " << i << " sticks out of the opening by over 2 cm";
      EXPECT_GE(box.min().z(), -0.002) << "item " << i << " below the floor";
      EXPECT_LE(box.max().z(), pod.height + bulge) << "item " << i << " above the top";
      EXPECT_LE(box.max().x(), pod.depth + bulge) << "item " << i << " beyond the back";
      EXPECT_LE(std::abs(box.min().y()), pod.width / 2 + bulge);
      EXPECT_LE(std::abs(box.max().y()), pod.width / 2 + bulge);
      double beyond = 0;
      for (const auto& v : items[i].vertices) {
        for (int f = 0; f < kNumWallFaces; ++f)
          beyond = std::max(beyond, BeyondWall(v, scene.walls[f]));
      }
      EXPECT_LE(beyond, 0.002) << "item " << i << " penetrates a wall";
      for (size_t j = i + 1; j < items.size(); ++j) {
        if (!items[i].Bounds().intersects(items[j].Bounds())) continue;
        EXPECT_LE(PairPenetration(items[i], items[j]), 0.002) << "items " << i << " and " << j;
      }
    }
    const double gcu = volume / pod.InteriorVolume();
    EXPECT_NEAR(gcu, scene.gcu, 1e-9);
    if (family == "high_clutter") {
      EXPECT_GT(gcu, 0.5);
    }
    if (family == "deformed") {
      EXPECT_GE(bulge, 0.02);
    }
  }
  const double rejection_rate =
      static_cast<double>(stats.physics_rejections) / (stats.physics_rejections + stats.scenes);
  ::testing::Test::RecordProperty("rejection_rate", std::to_string(rejection_rate));
  EXPECT_LT(rejection_rate, 0.5) << family << ": " << stats.physics_rejections
                                 << " physics rejections for " << stats.scenes << " scenes";
  // The clutter targets are statistics of the 50-seed sample; runs over
  // fewer seeds (the sanitizer job's 10) check the per-scene invariants only.
  if (family == "high_clutter" && seeds >= 50) {
    std::vector<double> items = stats.items;
    std::sort(items.begin(), items.end());
    const double median = items[items.size() / 2];
    const double at_least_18 = static_cast<double>(std::count_if(
                                   items.begin(), items.end(), [](double n) { return n >= 18; })) /
                               items.size();
    const int poses = stats.standing + stats.leaning + stats.lying;
    std::printf(
        "high_clutter over %d seeds: median %.0f items, %.0f %% with >= 18, %.1f families, "
        "standing %d leaning %d lying %d\n",
        stats.scenes, median, 100 * at_least_18, stats.families / stats.scenes, stats.standing,
        stats.leaning, stats.lying);
    EXPECT_GE(median, 12);
    EXPECT_GE(at_least_18, 0.25);
    EXPECT_GE(stats.families / stats.scenes, 5.0);
    EXPECT_GE(stats.standing, 0.1 * poses);
    EXPECT_GE(stats.lying, 0.1 * poses);
    EXPECT_GE(stats.leaning, 0.01 * poses);
  }
}

TEST(SceneGeneratorTest, DefaultScenesAreValid) { CheckFamily("default"); }
TEST(SceneGeneratorTest, SparseScenesAreValid) { CheckFamily("sparse"); }
TEST(SceneGeneratorTest, HighClutterScenesAreValidAndCluttered) { CheckFamily("high_clutter"); }
TEST(SceneGeneratorTest, DeformedScenesAreValidAndBulge) { CheckFamily("deformed"); }
TEST(SceneGeneratorTest, TestShiftScenesAreValid) { CheckFamily("test_shift"); }

TEST(SceneGeneratorTest, SameSeedGivesIdenticalScene) {
  const SceneConfig config =
      LoadSceneConfig(std::string(STOWSIM_SOURCE_ROOT) + "/scenes/default.yaml");
  EXPECT_EQ(io::SceneToJson(GenerateScene(config, 7)).dump(),
            io::SceneToJson(GenerateScene(config, 7)).dump());
  EXPECT_NE(io::SceneToJson(GenerateScene(config, 7)).dump(),
            io::SceneToJson(GenerateScene(config, 8)).dump());
}

/// How far the items reach into the band `width` wide along the side wall at
/// `side` (+1: y > 0), below `height` (m): the largest depth into the band of
/// points sampled over every item triangle (0 when the band is free).
double IntrusionIntoWallBand(const Scene& scene, double side, double width, double height) {
  constexpr int kSteps = 8;
  const double band = scene.pod.width / 2 - width;
  double deepest = 0;
  for (const SceneItem& item : scene.items) {
    const TriangleMesh mesh = item.MeshInB();
    for (const Eigen::Vector3i& t : mesh.triangles) {
      for (int i = 0; i <= kSteps; ++i) {
        for (int j = 0; i + j <= kSteps; ++j) {
          const double u = static_cast<double>(i) / kSteps, v = static_cast<double>(j) / kSteps;
          const Eigen::Vector3d p =
              (1 - u - v) * mesh.vertices[t[0]] + u * mesh.vertices[t[1]] + v * mesh.vertices[t[2]];
          if (p.z() < height) deepest = std::max(deepest, side * p.y() - band);
        }
      }
    }
  }
  return deepest;
}

/// high_clutter with one 3 cm gap flush with a side wall, free up to 19 cm, in
/// a share `probability` of the pods.
SceneConfig WithOneWallGap(double probability) {
  SceneConfig config =
      LoadSceneConfig(std::string(STOWSIM_SOURCE_ROOT) + "/scenes/high_clutter.yaml");
  config.gap_count = {1, 1};
  config.gap_probability = probability;
  config.gap_wall_fraction = 1;
  config.gap_width = {0.03, 0.03};
  config.gap_height = {0.19, 0.19};
  return config;
}

/// Whether one of the two side-wall bands 3 cm wide is free of items up to
/// 18 cm (1 cm below the gap's top, and 5 mm into the band, for what settling
/// moves).
bool HasAFreeWallBand(const Scene& scene) {
  return std::min(IntrusionIntoWallBand(scene, -1, 0.03, 0.18),
                  IntrusionIntoWallBand(scene, 1, 0.03, 0.18)) <= 0.005;
}

// A gap stays free of items up to its height through settling. With the gap
// only 13-15 cm high, 7 of these 8 pods have items 16-44 mm into both
// bands below 18 cm.
TEST(SceneGeneratorTest, AGapFlushWithASideWallStaysFreeUpToItsHeight) {
  const SceneConfig config = WithOneWallGap(1.0);
  const int seeds = std::min(8, EnvInt("STOWSIM_TEST_SEEDS", 50));
  for (int seed = 1; seed <= seeds; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scene scene = GenerateScene(config, seed);
    EXPECT_TRUE(HasAFreeWallBand(scene))
        << "left " << IntrusionIntoWallBand(scene, -1, 0.03, 0.18) << " m, right "
        << IntrusionIntoWallBand(scene, 1, 0.03, 0.18) << " m";
  }
}

// Whether a pod has its gap is drawn once per scene, so the GCU range (which
// rejects more of the packings that keep a gap) does not change the share:
// half the pods have one when gaps.probability is 0.5 (16 of these 24 show a
// free band: some pods without the gap have one too). Drawn per packing
// attempt, as before data version 4, 4 of the 24 did. Bounds: 2.5 standard
// deviations of a binomial each way.
TEST(SceneGeneratorTest, ThePodsWithAGapAreTheShareGapsProbabilitySays) {
  // A statistic of 24 pods: the sanitizer job's fewer seeds check the
  // per-scene invariant above only.
  if (EnvInt("STOWSIM_TEST_SEEDS", 50) < 50) GTEST_SKIP() << "STOWSIM_TEST_SEEDS < 50";
  const SceneConfig config = WithOneWallGap(0.5);
  const int seeds = 24;
  int with_gap = 0;
  for (int seed = 100; seed < 100 + seeds; ++seed)
    with_gap += HasAFreeWallBand(GenerateScene(config, seed));
  EXPECT_GE(with_gap, 6) << with_gap << " of " << seeds << " pods";
  EXPECT_LE(with_gap, 18) << with_gap << " of " << seeds << " pods";
}

TEST(SceneGeneratorTest, ExhaustedAttemptsAreReported) {
  SceneConfig config = LoadSceneConfig(std::string(STOWSIM_SOURCE_ROOT) + "/scenes/sparse.yaml");
  config.gcu = {0.99, 1.0};  // unreachable
  config.max_attempts = 3;
  try {
    GenerateScene(config, 1);
    FAIL() << "expected SceneGenerationError";
  } catch (const SceneGenerationError& e) {
    EXPECT_NE(std::string(e.what()).find("all 3 attempts rejected"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace stowsim::sim
