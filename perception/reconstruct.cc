#include "perception/reconstruct.h"

#include <sstream>

#include "perception/backproject.h"
#include "perception/marching_cubes.h"
#include "perception/tsdf.h"
#include "perception/wall_fit.h"

namespace stowsim::perception {

TsdfOptions ReconstructOptions::Fusion() const {
  TsdfOptions o;
  o.voxel = voxel;
  o.truncation = truncation;
  o.max_depth_extent = max_depth_extent;
  o.front_extent = front_extent;
  o.top_fraction = top_fraction;
  o.dense_coverage_lo = dense_coverage_lo;
  o.dense_coverage_hi = dense_coverage_hi;
  o.lateral_margin = lateral_margin;
  o.fill_passes = fill_passes;
  o.min_object_pixels = min_object_pixels;
  return o;
}

std::string DescribeOptions(const ReconstructOptions& o) {
  std::ostringstream out;
  out << "voxel " << o.voxel << " m, truncation " << o.truncation << " m, wall_nodes "
      << o.wall_nodes << ", max_depth_extent " << o.max_depth_extent << " m, front_extent "
      << o.front_extent << " m, top_fraction " << o.top_fraction << ", dense_coverage "
      << o.dense_coverage_lo << " to " << o.dense_coverage_hi << ", lateral_margin "
      << o.lateral_margin << " m, fill_passes " << o.fill_passes << ", min_object_pixels "
      << o.min_object_pixels;
  return out.str();
}

Reconstruction Reconstruct(const Observation& observation, const ReconstructOptions& options) {
  Reconstruction out;
  const PointCloud cloud = BackProject(observation);
  out.walls = FitWalls(cloud, observation.pod, options.wall_nodes);
  out.lip = observation.pod.LipMesh();

  const ObjectFusion fusion(observation, cloud, out.walls, options.Fusion());
  for (const int id : fusion.object_ids()) {
    TriangleMesh mesh = MarchingCubes(fusion.Fuse(id));
    if (mesh.triangles.empty()) continue;
    out.objects.push_back(std::move(mesh));
    out.object_ids.push_back(id);
  }
  return out;
}

}  // namespace stowsim::perception
