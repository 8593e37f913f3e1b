#include "generator/perceive.h"

#include <opencv2/imgproc.hpp>

#include "core/voxel_grid.h"
#include "perception/reconstruct.h"
#include "perception/voxelize.h"

namespace stowsim::generator {

io::EpisodePerception Perceive(const io::Episode& episode, const BladeSpec& blade) {
  io::EpisodePerception p = ReconstructEpisode(episode);
  SetBladeTarget(blade, episode.critical().placement, &p);
  return p;
}

void SetBladeTarget(const BladeSpec& blade, const BladePlacement& placement,
                    io::EpisodePerception* perception) {
  perception->blade = perception::VoxelizeBlade(blade, placement);
}

perception::ReconstructOptions EpisodeReconstructOptions() { return {}; }

perception::Observation ObservationOf(const sim::Scene& scene, const cv::Mat& depth,
                                      const cv::Mat& mask) {
  perception::Observation obs;
  obs.depth = depth;
  obs.mask = mask;
  obs.intrinsics = scene.intrinsics;
  obs.X_BC = scene.X_BC;
  obs.pod = scene.pod;
  return obs;
}

perception::Observation ObservationOf(const io::EpisodeInputs& inputs) {
  perception::Observation obs;
  obs.depth = inputs.depth;
  obs.mask = inputs.mask;
  obs.intrinsics = inputs.intrinsics;
  obs.X_BC = inputs.X_BC;
  return obs;
}

io::EpisodePerception ReconstructEpisode(const io::Episode& episode) {
  const perception::Reconstruction recon = perception::Reconstruct(
      ObservationOf(episode.scene, episode.depth, episode.mask), EpisodeReconstructOptions());
  io::EpisodePerception p;
  p.walls = recon.walls;
  p.objects = recon.objects;
  p.object_ids = recon.object_ids;
  p.occupy =
      perception::VoxelizeMeshes(recon.walls, recon.lip, recon.objects, /*objects_only=*/false);
  p.object =
      perception::VoxelizeMeshes(recon.walls, recon.lip, recon.objects, /*objects_only=*/true);
  return p;
}

validator::CostGeometry CostGeometryFromPerception(const io::EpisodePerception& perception,
                                                   const PodGeometry& pod) {
  validator::CostGeometry g;
  g.walls = perception.walls;
  g.lip = pod.LipMesh();
  g.items = perception.objects;
  g.width = pod.width;
  g.height = pod.height;
  g.depth = pod.depth;
  return g;
}

validator::CostField PolicyField(const io::EpisodePerception& perception, const PodGeometry& pod) {
  return validator::CostField(CostGeometryFromPerception(perception, pod), kPolicyItemBand,
                              kPolicyItemSpacing, kPolicyWallSpacing);
}

cv::Mat VoxelChannelsImage(const io::EpisodePerception& perception) {
  constexpr int kScale = 4, kGap = 3, kSlices = 8;
  const int tile = kVoxels * kScale;
  cv::Mat out(3 * tile + 2 * kGap, kSlices * tile + (kSlices - 1) * kGap, CV_8UC3,
              cv::Scalar(90, 90, 90));
  const std::vector<uint8_t>* channels[3] = {&perception.occupy, &perception.object,
                                             &perception.blade};
  const cv::Scalar colors[3] = {cv::Scalar(200, 200, 200), cv::Scalar(60, 160, 240),
                                cv::Scalar(60, 220, 60)};
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < kSlices; ++k) {
      // Horizontal slice iz, seen from above: rows = x (the back wall at the top),
      // columns = y (the pod's left on the left, as the camera sees it).
      const int iz = 2 + 4 * k;
      cv::Mat small(kVoxels, kVoxels, CV_8UC1, cv::Scalar(0));
      for (int ix = 0; ix < kVoxels; ++ix) {
        for (int iy = 0; iy < kVoxels; ++iy) {
          if ((*channels[c])[VoxelIndex(ix, iy, iz)])
            small.at<uint8_t>(kVoxels - 1 - ix, kVoxels - 1 - iy) = 255;
        }
      }
      cv::Mat big;
      cv::resize(small, big, cv::Size(tile, tile), 0, 0, cv::INTER_NEAREST);
      cv::Mat roi = out(cv::Rect(k * (tile + kGap), c * (tile + kGap), tile, tile));
      roi.setTo(cv::Scalar(0, 0, 0));
      roi.setTo(colors[c], big);
    }
  }
  return out;
}

}  // namespace stowsim::generator
