#include "perception/reconstruct.h"

#include "perception/backproject.h"
#include "perception/marching_cubes.h"
#include "perception/wall_fit.h"
#include "perception/tsdf.h"

namespace stowsim::perception {

Reconstruction Reconstruct(const Observation& observation, const ReconstructOptions& options) {
  Reconstruction out;
  const PointCloud cloud = BackProject(observation);
  out.walls = FitWalls(cloud, observation.pod, options.wall_nodes);
  out.lip = observation.pod.LipMesh();

  TsdfOptions tsdf;
  tsdf.voxel = options.voxel;
  tsdf.truncation = options.truncation;
  tsdf.max_depth_extent = options.max_depth_extent;
  tsdf.fill_passes = options.fill_passes;
  tsdf.min_object_pixels = options.min_object_pixels;
  const ObjectFusion fusion(observation, cloud, out.walls, tsdf);
  for (const int id : fusion.object_ids()) {
    TriangleMesh mesh = MarchingCubes(fusion.Fuse(id));
    if (mesh.triangles.empty()) continue;
    out.objects.push_back(std::move(mesh));
    out.object_ids.push_back(id);
  }
  return out;
}

}  // namespace stowsim::perception
