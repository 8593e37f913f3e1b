#include "validator/scene_geometry.h"

namespace stowsim::validator {

CostGeometry CostGeometryFromScene(const sim::Scene& scene) {
  CostGeometry geometry;
  for (int f = 0; f < kNumWallFaces; ++f) geometry.walls[f] = scene.walls[f];
  geometry.lip = scene.lip;
  geometry.items.reserve(scene.items.size());
  for (const sim::SceneItem& item : scene.items) geometry.items.push_back(item.MeshInB());
  geometry.width = scene.pod.width;
  geometry.height = scene.pod.height;
  geometry.depth = scene.pod.depth;
  return geometry;
}

}  // namespace stowsim::validator
