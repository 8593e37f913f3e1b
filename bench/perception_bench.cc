// Perception benchmark: milliseconds per scene for single-view reconstruction
// (back-projection, wall fit, per-object TSDF fusion and carving, marching
// cubes) plus voxelization of O_occupy and O_object, on ONE core
// (cv::setNumThreads(1)), over default scenes with the depth-noise model; and
// the reconstruction quality by family (the metrics of
// tests/perception/reconstruct_test.cc): IoU of O_occupy over the whole grid
// and inside the pod interior box only, and of O_object over the whole grid, noise-free and noisy,
// against the simulator's true meshes. One JSON object per result (DESIGN.md §8); timings are the
// minimum over repetitions per scene, reported as min and median over scenes.
//
// The IoU uses seeds FIRST..FIRST+N-1 (--first-seed, default 1; --seeds N) of
// every family, or of the one --family names (a held-out measurement: seeds the
// tuning never saw).
//
//   build/bench/perception_bench [--scenes 10] [--repetitions 3] [--seeds 5] [--first-seed 1]
//                                [--family NAME] [--no-iou] [--no-timing]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/voxel_grid.h"
#include "generator/perceive.h"
#include "perception/backproject.h"
#include "perception/marching_cubes.h"
#include "perception/reconstruct.h"
#include "perception/tsdf.h"
#include "perception/voxelize.h"
#include "perception/wall_fit.h"
#include "sim/scene.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"

namespace {

namespace generator = stowsim::generator;
namespace sim = stowsim::sim;
using stowsim::kVoxelCount;
using stowsim::perception::Observation;
using stowsim::perception::OccupancyGrid;
using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

sim::SceneConfig Family(const std::string& name) {
  return sim::LoadSceneConfig(std::string(STOWSIM_SOURCE_ROOT) + "/scenes/" + name + ".yaml");
}

Observation MakeObservation(const sim::Scene& scene, const sim::RenderOutput& view) {
  return generator::ObservationOf(scene, view.depth, view.mask);
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

void PrintTiming(const std::string& name, const std::vector<double>& ms, int repetitions) {
  for (const char* agg : {"min", "median"}) {
    const double value =
        std::strcmp(agg, "min") == 0 ? *std::min_element(ms.begin(), ms.end()) : Median(ms);
    std::printf(
        "{\"name\": \"%s_ms_%s\", \"value\": %.3f, \"unit\": \"ms\", \"conditions\": {\"family\": "
        "\"default\", \"scenes\": %zu, \"repetitions\": %d, \"threads\": 1, \"noisy\": true}}\n",
        name.c_str(), agg, value, ms.size(), repetitions);
  }
}

/// One timed pass: the stages of Reconstruct() spelled out, then voxelization.
struct StageTimes {
  double backproject = 0, wall_fit = 0, fusion = 0, meshing = 0, voxelize = 0;
  double Total() const { return backproject + wall_fit + fusion + meshing + voxelize; }
};

StageTimes TimeOnce(const Observation& obs) {
  namespace p = stowsim::perception;
  StageTimes t;
  const p::ReconstructOptions options;
  const auto t0 = Clock::now();
  const p::PointCloud cloud = p::BackProject(obs);
  const auto t1 = Clock::now();
  const auto walls = p::FitWalls(cloud, obs.pod, options.wall_nodes);
  const auto t2 = Clock::now();
  const p::ObjectFusion fusion(obs, cloud, walls, options.Fusion());
  std::vector<p::ScalarGrid> grids;
  for (const int id : fusion.object_ids()) grids.push_back(fusion.Fuse(id));
  const auto t3 = Clock::now();
  std::vector<stowsim::TriangleMesh> objects;
  for (const p::ScalarGrid& g : grids) objects.push_back(p::MarchingCubes(g));
  const auto t4 = Clock::now();
  const OccupancyGrid occupy = p::VoxelizeMeshes(walls, obs.pod.LipMesh(), objects, false);
  const OccupancyGrid object = p::VoxelizeMeshes(walls, obs.pod.LipMesh(), objects, true);
  const auto t5 = Clock::now();
  if (occupy.size() != object.size()) std::abort();
  t.backproject = Ms(t0, t1);
  t.wall_fit = Ms(t1, t2);
  t.fusion = Ms(t2, t3);
  t.meshing = Ms(t3, t4);
  t.voxelize = Ms(t4, t5);
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  namespace p = stowsim::perception;
  int scenes = 10, repetitions = 3, seeds = 5, first_seed = 1;
  bool iou = true, timing = true;
  std::vector<std::string> families = {"default", "sparse", "high_clutter", "deformed",
                                       "test_shift"};
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--scenes") && i + 1 < argc)
      scenes = std::max(1, std::atoi(argv[++i]));
    if (!std::strcmp(argv[i], "--repetitions") && i + 1 < argc) {
      repetitions = std::max(1, std::atoi(argv[++i]));
    }
    if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) seeds = std::max(1, std::atoi(argv[++i]));
    if (!std::strcmp(argv[i], "--first-seed") && i + 1 < argc) first_seed = std::atoi(argv[++i]);
    if (!std::strcmp(argv[i], "--family") && i + 1 < argc) families = {argv[++i]};
    if (!std::strcmp(argv[i], "--no-iou")) iou = false;
    if (!std::strcmp(argv[i], "--no-timing")) timing = false;
  }
  cv::setNumThreads(1);
  sim::Renderer renderer(640, 480);

  // Timing: default scenes, noisy views, the best of `repetitions` per scene.
  if (timing) {
    const sim::SceneConfig config = Family("default");
    std::vector<double> total, stages[5];
    for (int s = 0; s < scenes; ++s) {
      const sim::Scene scene = sim::GenerateScene(config, 1 + s);
      const sim::RenderOutput view = sim::RenderScene(scene, &renderer, config.depth_noise, true);
      const Observation obs = MakeObservation(scene, view);
      StageTimes best;
      for (int r = 0; r < repetitions; ++r) {
        const StageTimes t = TimeOnce(obs);
        if (r == 0 || t.Total() < best.Total()) best = t;
      }
      total.push_back(best.Total());
      const double parts[5] = {best.backproject, best.wall_fit, best.fusion, best.meshing,
                               best.voxelize};
      for (int k = 0; k < 5; ++k) stages[k].push_back(parts[k]);
    }
    PrintTiming("reconstruct_and_voxelize", total, repetitions);
    const char* names[5] = {"backproject", "wall_fit", "tsdf_fusion", "marching_cubes",
                            "voxelize_occupy_and_object"};
    for (int k = 0; k < 5; ++k) PrintTiming(names[k], stages[k], repetitions);
  }

  if (!iou) return 0;
  for (const std::string& name : families) {
    const char* family = name.c_str();
    const sim::SceneConfig config = Family(name);
    double channel[2] = {0, 0}, occupy[2] = {0, 0}, object[2] = {0, 0};
    for (int s = 0; s < seeds; ++s) {
      const sim::Scene scene = sim::GenerateScene(config, first_seed + s);
      std::vector<stowsim::TriangleMesh> items;
      for (const sim::SceneItem& item : scene.items) items.push_back(item.MeshInB());
      const OccupancyGrid truth = p::VoxelizeMeshes(scene.walls, scene.lip, items, false);
      const OccupancyGrid truth_objects = p::VoxelizeMeshes(scene.walls, scene.lip, items, true);
      const OccupancyGrid interior = p::PodInteriorRegion(scene.pod), all(kVoxelCount, 1);
      for (const int noisy : {0, 1}) {
        const sim::RenderOutput view =
            sim::RenderScene(scene, &renderer, config.depth_noise, noisy);
        const p::Reconstruction rec = p::Reconstruct(MakeObservation(scene, view));
        const OccupancyGrid ours = p::VoxelizeMeshes(rec.walls, rec.lip, rec.objects, false);
        channel[noisy] += p::OccupancyIoU(ours, truth, all) / seeds;
        occupy[noisy] += p::OccupancyIoU(ours, truth, interior) / seeds;
        object[noisy] += p::OccupancyIoU(p::VoxelizeMeshes(rec.walls, rec.lip, rec.objects, true),
                                         truth_objects, all) /
                         seeds;
      }
    }
    for (const int noisy : {0, 1}) {
      std::printf(
          "{\"name\": \"occupy_iou_grid\", \"value\": %.4f, \"unit\": \"IoU\", \"conditions\": "
          "{\"family\": \"%s\", \"first_seed\": %d, \"seeds\": %d, \"noisy\": %s}}\n",
          channel[noisy], family, first_seed, seeds, noisy ? "true" : "false");
      std::printf(
          "{\"name\": \"occupy_iou_interior\", \"value\": %.4f, \"unit\": \"IoU\", \"conditions\": "
          "{\"family\": \"%s\", \"first_seed\": %d, \"seeds\": %d, \"noisy\": %s}}\n",
          occupy[noisy], family, first_seed, seeds, noisy ? "true" : "false");
      std::printf(
          "{\"name\": \"object_iou_grid\", \"value\": %.4f, \"unit\": \"IoU\", \"conditions\": "
          "{\"family\": \"%s\", \"first_seed\": %d, \"seeds\": %d, \"noisy\": %s}}\n",
          object[noisy], family, first_seed, seeds, noisy ? "true" : "false");
    }
  }
  return 0;
}
