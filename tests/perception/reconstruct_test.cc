// Single-view reconstruction of rendered simulator scenes, measured against the
// simulator's true meshes in the 32^3 voxel grid, plus marching-cubes basics.
//
// What is measured, VoxelizeMeshes(reconstruction) against VoxelizeMeshes(true
// walls, lip, item meshes), as intersection over union:
//  - O_occupy over the whole grid: the channel the network sees (walls beyond
//    their surfaces, lip, objects). This is the check the reconstruction was
//    asked to pass: >= 0.80 noise-free, >= 0.70 with the family's depth noise,
//    mean over the seeds of the default family. Walls make up about a third of
//    the grid and are fitted well, so this number is high;
//  - O_occupy over the voxels whose centre lies inside the nominal pod interior
//    box (x in [0, depth], |y| <= width / 2, z in [0, height]): the objects and
//    inward wall bulges only. A single view leaves the backs of most items and
//    whole items behind others unseen; the carving rules of perception/tsdf.h
//    recover part of them. Since the coarser bottle, polybag and pouch meshes
//    (2026-12-22): 0.607 / 0.586 on default seeds 1..12, 0.576 / 0.558 on
//    seeds 1..24 (0.583 / 0.569 before them, 0.601 / 0.580 with the former
//    13-node walls). The mean moves by several points with the seeds (seeds
//    1..5 alone: 0.543 / 0.527 now, 0.593 / 0.584 before), so the floor is
//    asserted over 12 seeds, a few points under their mean, not at 0.80: tools/iou_probe
//    shows every remaining miss and false hit lies in space hidden behind an
//    item, where no rule we measured does better (see the README);
//  - O_object over the whole grid: reported only.
//
// STOWSIM_TEST_SEEDS (default 12 for the default family's floors, 5 for the
// table of families) and STOWSIM_TEST_SEED_BASE (default 1) set the seeds, so a
// failure can be replayed.
#include "perception/reconstruct.h"
#include "tests/perception/testing/rendered_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"
#include "core/voxel_grid.h"
#include "perception/marching_cubes.h"
#include "perception/voxelize.h"
#include "sim/scene.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"

namespace stowsim::perception {
namespace {

using ::testing::HasSubstr;

int EnvInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::atoi(v) : fallback;
}

sim::SceneConfig LoadFamily(const std::string& family) {
  return sim::LoadSceneConfig(std::string(STOWSIM_SOURCE_ROOT) + "/scenes/" + family + ".yaml");
}

using testing::MakeObservation;

struct SceneScore {
  double channel_iou = 0;  ///< O_occupy over the whole grid
  double occupy_iou = 0;   ///< O_occupy inside the interior box
  double object_iou = 0;   ///< O_object over the whole grid
  bool closed = true;      ///< every object mesh closed and consistently oriented
  int objects = 0;
};

SceneScore Score(const sim::Scene& scene, const Reconstruction& rec) {
  std::vector<TriangleMesh> items;
  for (const sim::SceneItem& item : scene.items) items.push_back(item.MeshInB());
  const OccupancyGrid truth = VoxelizeMeshes(scene.walls, scene.lip, items, false);
  const OccupancyGrid truth_objects = VoxelizeMeshes(scene.walls, scene.lip, items, true);
  const OccupancyGrid ours = VoxelizeMeshes(rec.walls, rec.lip, rec.objects, false);
  const OccupancyGrid ours_objects = VoxelizeMeshes(rec.walls, rec.lip, rec.objects, true);
  SceneScore s;
  s.channel_iou = OccupancyIoU(ours, truth, OccupancyGrid(kVoxelCount, 1));
  s.occupy_iou = OccupancyIoU(ours, truth, PodInteriorRegion(scene.pod));
  s.object_iou = OccupancyIoU(ours_objects, truth_objects, OccupancyGrid(kVoxelCount, 1));
  for (const TriangleMesh& m : rec.objects) s.closed &= IsClosedOriented(m);
  s.objects = static_cast<int>(rec.objects.size());
  return s;
}

struct FamilyScore {
  double channel_clean = 0, channel_noisy = 0;
  double occupy_clean = 0, occupy_noisy = 0, object_clean = 0, object_noisy = 0;
  bool closed = true;
  int scenes = 0;
};

FamilyScore ScoreFamily(const std::string& family, sim::Renderer* renderer, int default_seeds) {
  const sim::SceneConfig config = LoadFamily(family);
  const int seeds = std::max(1, EnvInt("STOWSIM_TEST_SEEDS", default_seeds));
  const int base = EnvInt("STOWSIM_TEST_SEED_BASE", 1);
  FamilyScore f;
  for (int s = 0; s < seeds; ++s) {
    const sim::Scene scene = sim::GenerateScene(config, base + s);
    for (const bool noisy : {false, true}) {
      const sim::RenderOutput view = sim::RenderScene(scene, renderer, config.depth_noise, noisy);
      const SceneScore score = Score(scene, Reconstruct(MakeObservation(scene, view)));
      (noisy ? f.channel_noisy : f.channel_clean) += score.channel_iou / seeds;
      (noisy ? f.occupy_noisy : f.occupy_clean) += score.occupy_iou / seeds;
      (noisy ? f.object_noisy : f.object_clean) += score.object_iou / seeds;
      f.closed &= score.closed;
    }
  }
  f.scenes = seeds;
  return f;
}

// The targets the reconstruction was asked for, on the O_occupy channel.
constexpr double kChannelClean = 0.80;
constexpr double kChannelNoisy = 0.70;
// Interior-only regression floors (see the file comment).
constexpr double kInteriorCleanFloor = 0.56;
constexpr double kInteriorNoisyFloor = 0.55;

TEST(ReconstructTest, DefaultFamilyOccupancyIoUMeetsItsTargets) {
  sim::Renderer renderer(640, 480);
  const FamilyScore f = ScoreFamily("default", &renderer, 12);
  std::printf(
      "default over %d seeds: O_occupy IoU %.3f noise-free, %.3f noisy; "
      "interior only %.3f / %.3f\n",
      f.scenes, f.channel_clean, f.channel_noisy, f.occupy_clean, f.occupy_noisy);
  EXPECT_GE(f.channel_clean, kChannelClean);
  EXPECT_GE(f.channel_noisy, kChannelNoisy);
  EXPECT_GE(f.occupy_clean, kInteriorCleanFloor);
  EXPECT_GE(f.occupy_noisy, kInteriorNoisyFloor);
  EXPECT_TRUE(f.closed);
}

TEST(ReconstructTest, PrintsIoUTableByFamily) {
  sim::Renderer renderer(640, 480);
  std::printf("%-13s %8s %8s %8s %8s %8s %8s\n", "family", "chan", "chan+n", "int", "int+n", "obj",
              "obj+n");
  for (const char* family : {"default", "sparse", "high_clutter", "deformed", "test_shift"}) {
    const FamilyScore f = ScoreFamily(family, &renderer, 5);
    std::printf("%-13s %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f\n", family, f.channel_clean,
                f.channel_noisy, f.occupy_clean, f.occupy_noisy, f.object_clean, f.object_noisy);
    EXPECT_TRUE(f.closed) << family;
    // Far below the default thresholds: only catches a reconstruction that fails outright.
    EXPECT_GT(f.occupy_clean, 0.4) << family;
  }
}

TEST(ReconstructTest, ObjectMeshesAreClosedAndOutwardWound) {
  const sim::SceneConfig config = LoadFamily("default");
  const sim::Scene scene = sim::GenerateScene(config, 3);
  sim::Renderer renderer(scene.intrinsics.width, scene.intrinsics.height);
  const sim::RenderOutput view = sim::RenderScene(scene, &renderer, config.depth_noise, true);
  const Reconstruction rec = Reconstruct(MakeObservation(scene, view));
  ASSERT_FALSE(rec.objects.empty());
  ASSERT_EQ(rec.objects.size(), rec.object_ids.size());
  for (size_t i = 0; i < rec.objects.size(); ++i) {
    EXPECT_TRUE(IsClosedOriented(rec.objects[i])) << "object id " << rec.object_ids[i];
    EXPECT_GT(rec.objects[i].Volume(), 0) << "object id " << rec.object_ids[i];
    EXPECT_GE(rec.object_ids[i], kFirstItemId);
  }
  for (int f = 0; f < kNumWallFaces; ++f) {
    EXPECT_EQ(rec.walls[f].vertices.size(), 13u * 13u) << Name(static_cast<WallFace>(f));
  }
  EXPECT_NEAR(rec.lip.Volume(), scene.pod.LipMesh().Volume(), 1e-12);
}

TEST(ReconstructTest, ViewWithoutObjectsGivesWallsAndLipOnly) {
  const sim::SceneConfig config = LoadFamily("sparse");
  const sim::Scene scene = sim::GenerateScene(config, 2);
  sim::Renderer renderer(scene.intrinsics.width, scene.intrinsics.height);
  const sim::RenderOutput view = sim::RenderScene(scene, &renderer, config.depth_noise, false);
  Observation obs = MakeObservation(scene, view);
  // Erase the objects: their pixels become "no return" background.
  obs.depth = view.depth.clone();
  obs.mask = view.mask.clone();
  for (int v = 0; v < obs.mask.rows; ++v) {
    for (int u = 0; u < obs.mask.cols; ++u) {
      if (obs.mask.at<uint8_t>(v, u) >= kFirstItemId) {
        obs.mask.at<uint8_t>(v, u) = kMaskBackground;
        obs.depth.at<float>(v, u) = 0;
      }
    }
  }
  const Reconstruction rec = Reconstruct(obs);
  EXPECT_TRUE(rec.objects.empty());
  EXPECT_TRUE(rec.object_ids.empty());
  EXPECT_FALSE(rec.lip.triangles.empty());
  const OccupancyGrid objects = VoxelizeMeshes(rec.walls, rec.lip, rec.objects, true);
  EXPECT_EQ(std::count(objects.begin(), objects.end(), 1), 0);
}

TEST(ReconstructTest, RefusesAMalformedObservationNamingTheField) {
  const sim::SceneConfig config = LoadFamily("sparse");
  const sim::Scene scene = sim::GenerateScene(config, 2);
  sim::Renderer renderer(scene.intrinsics.width, scene.intrinsics.height);
  const sim::RenderOutput view = sim::RenderScene(scene, &renderer, config.depth_noise, false);
  Observation obs = MakeObservation(scene, view);
  view.depth.convertTo(obs.depth, CV_16U, 10000.0);
  try {
    Reconstruct(obs);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("depth.type"));
    EXPECT_THAT(e.what(), HasSubstr("CV_32FC1"));
  }
}

/// A sphere's signed distance on a grid.
ScalarGrid SphereGrid(const Eigen::Vector3d& centre, double radius, double spacing, int n) {
  ScalarGrid g;
  g.Reset(centre - Eigen::Vector3d::Constant(spacing * (n - 1) / 2.0), spacing,
          Eigen::Vector3i::Constant(n), 0.0f);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        g.values[g.Index(i, j, k)] =
            static_cast<float>((g.Position(i, j, k) - centre).norm() - radius);
      }
    }
  }
  return g;
}

TEST(MarchingCubesTest, SphereIsClosedOutwardAndHasTheRightVolume) {
  const double r = 0.03;
  const TriangleMesh m = MarchingCubes(SphereGrid(Eigen::Vector3d(0.1, 0, 0.05), r, 0.002, 40));
  ASSERT_TRUE(IsClosedOriented(m));
  const double exact = 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(m.Volume(), exact, 0.02 * exact);  // positive: wound outward
}

TEST(MarchingCubesTest, SurfaceTouchingTheGridBorderIsStillClosed) {
  // The sphere pokes out of the grid on every side: the virtual padding closes it.
  const TriangleMesh m = MarchingCubes(SphereGrid(Eigen::Vector3d::Zero(), 0.02, 0.002, 16));
  EXPECT_TRUE(IsClosedOriented(m));
  EXPECT_GT(m.Volume(), 0);
}

TEST(MarchingCubesTest, RandomFieldsGiveClosedOrientedMeshes) {
  // Every one of the 256 cases and every ambiguous face turns up in random fields.
  uint64_t state = 12345;
  const auto next = [&state] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<float>((state >> 33) % 2001) / 1000.0f - 1.0f;
  };
  for (int trial = 0; trial < 20; ++trial) {
    ScalarGrid g;
    g.Reset(Eigen::Vector3d::Zero(), 0.01, Eigen::Vector3i(7, 8, 9), 0.0f);
    for (float& v : g.values) v = next();
    const TriangleMesh m = MarchingCubes(g);
    EXPECT_TRUE(IsClosedOriented(m)) << "trial " << trial;
  }
}

TEST(MarchingCubesTest, EmptyAndAllOutsideGridsGiveNoTriangles) {
  ScalarGrid g;
  EXPECT_TRUE(MarchingCubes(g).triangles.empty());
  g.Reset(Eigen::Vector3d::Zero(), 0.01, Eigen::Vector3i(4, 4, 4), 1.0f);
  EXPECT_TRUE(MarchingCubes(g).triangles.empty());
}

}  // namespace
}  // namespace stowsim::perception
