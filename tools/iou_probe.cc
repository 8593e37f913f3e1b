// iou_probe: development aid. Breaks the interior O_occupy IoU of the
// reconstruction down into where its misses and false hits are (behind an
// observed item, visible free space, wall voxels), per seed, and prints the
// interior and whole-grid means. Usage: iou_probe [family] [seeds] [noisy 0|1];
// ITEMS=1 also lists every true item's missed voxels and visible pixels.
// Run from the source root.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/voxel_grid.h"
#include "generator/perceive.h"
#include "perception/reconstruct.h"
#include "perception/voxelize.h"
#include "sim/renderer.h"
#include "sim/scene.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"

using namespace stowsim;

int main(int argc, char** argv) {
  const std::string family = argc > 1 ? argv[1] : "default";
  const int seeds = argc > 2 ? std::atoi(argv[2]) : 5;
  const bool noisy = argc > 3 && std::atoi(argv[3]) != 0;
  const sim::SceneConfig config = sim::LoadSceneConfig("scenes/" + family + ".yaml");
  sim::Renderer renderer(640, 480);
  double mean = 0, whole = 0;
  for (int s = 1; s <= seeds; ++s) {
    const sim::Scene scene = sim::GenerateScene(config, s);
    const sim::RenderOutput view = sim::RenderScene(scene, &renderer, config.depth_noise, noisy);
    const perception::Observation obs = generator::ObservationOf(scene, view.depth, view.mask);
    const perception::Reconstruction rec = perception::Reconstruct(obs);
    std::vector<TriangleMesh> items;
    for (const auto& item : scene.items) items.push_back(item.MeshInB());
    const auto truth = perception::VoxelizeMeshes(scene.walls, scene.lip, items, false);
    const auto truth_walls = perception::VoxelizeMeshes(scene.walls, scene.lip, {}, false);
    const auto ours = perception::VoxelizeMeshes(rec.walls, rec.lip, rec.objects, false);
    const auto ours_walls = perception::VoxelizeMeshes(rec.walls, rec.lip, {}, false);
    // visibility of voxel centres: project, compare with noise-free depth.
    const auto interior = perception::PodInteriorRegion(scene.pod);
    const Eigen::Isometry3d X_CB = scene.X_BC.inverse();
    int tp = 0, fp = 0, fn = 0, fn_vis = 0, fn_self = 0, fn_other = 0, fn_wall = 0, fp_wall = 0;
    int fp_front = 0, fp_hidden = 0;
    int fn_unrec = 0;
    for (int ix = 0; ix < kVoxels; ++ix)
      for (int iy = 0; iy < kVoxels; ++iy)
        for (int iz = 0; iz < kVoxels; ++iz) {
          const int i = VoxelIndex(ix, iy, iz);
          if (!interior[i]) continue;
          const Eigen::Vector3d c = VoxelCenter(ix, iy, iz);
          const bool t = truth[i], o = ours[i];
          if (t && o) ++tp;
          const Eigen::Vector3d p = X_CB * c;
          const double u = scene.intrinsics.fx * p.x() / p.z() + scene.intrinsics.cx;
          const double v = scene.intrinsics.fy * p.y() / p.z() + scene.intrinsics.cy;
          int id = -1;
          float d = 0;
          if (u >= 0 && v >= 0 && u < 640 && v < 480) {
            d = view.depth.at<float>(int(v), int(u));
            id = view.mask.at<uint8_t>(int(v), int(u));
          }
          const bool visible_free = d > 0 && d > p.z() + 0.005;
          if (t && !o) {
            ++fn;
            if (truth_walls[i])
              ++fn_wall;
            else if (visible_free)
              ++fn_vis;
            else {
              // which item is the truth voxel in? approximate: mask id at pixel
              bool found = false;
              for (size_t k = 0; k < rec.object_ids.size(); ++k)
                if (rec.object_ids[k] == id) found = true;
              if (id >= kFirstItemId && !found)
                ++fn_unrec;
              else if (id >= kFirstItemId)
                ++fn_self;
              else
                ++fn_other;
            }
          }
          if (!t && o) {
            ++fp;
            if (ours_walls[i])
              ++fp_wall;
            else if (visible_free)
              ++fp_front;
            else
              ++fp_hidden;
          }
        }
    whole +=
        perception::OccupancyIoU(ours, truth, perception::OccupancyGrid(kVoxelCount, 1)) / seeds;
    const double iou = double(tp) / (tp + fp + fn);
    mean += iou / seeds;
    // Misses per true item: its voxels not in ours, and its visible pixel count.
    for (size_t k = 0; k < scene.items.size(); ++k) {
      const auto g = perception::VoxelizeSolid(items[k]);
      int n = 0, miss = 0, extra_id = kFirstItemId + int(k);
      for (int i = 0; i < kVoxelCount; ++i) {
        n += g[i];
        miss += g[i] && !ours[i];
      }
      const int px = cv::countNonZero(view.mask == extra_id);
      if (std::getenv("ITEMS"))
        std::printf(
            "   item %zu %-9s voxels %4d missed %4d pixels %6d size %.3f %.3f %.3f at %.3f %.3f "
            "%.3f\n",
            k, scene.items[k].family.c_str(), n, miss, px, scene.items[k].scale.x(),
            scene.items[k].scale.y(), scene.items[k].scale.z(),
            scene.items[k].X_BI.translation().x(), scene.items[k].X_BI.translation().y(),
            scene.items[k].X_BI.translation().z());
    }
    std::printf(
        "seed %d items %zu rec %zu iou %.3f tp %d | fn %d (wall %d visible %d hidden-behind-item "
        "%d unrec %d other %d) | fp %d (wall %d front %d hidden %d)\n",
        s, scene.items.size(), rec.objects.size(), iou, tp, fn, fn_wall, fn_vis, fn_self, fn_unrec,
        fn_other, fp, fp_wall, fp_front, fp_hidden);
  }
  std::printf("mean interior %.3f whole-grid %.3f\n", mean, whole);
}
