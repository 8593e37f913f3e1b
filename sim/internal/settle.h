#pragma once
/// @file Physics settling of a spawned scene in Bullet.
///
/// The fabric walls (left, right, back, top) use a compliant-wall model rather
/// than btSoftBody cloth (README, "Fabric walls", has the measurements behind
/// that choice): each wall is a static triangle mesh in its current shape; after
/// the items come to rest, the normal contact forces they press onto a wall
/// displace it outward by a smooth, edge-windowed response (stiffness N/m,
/// spread m, from the config), and the items settle again against the new
/// shape, config.wall_response_rounds times. The rest shape is the nominal
/// plane displaced by the wall's worn-fabric bulge.

#include <array>
#include <string>
#include <vector>

#include "sim/internal/wall_bulge.h"
#include "sim/pod.h"
#include "sim/scene.h"
#include "sim/scene_config.h"

namespace stowsim::sim::internal {

/// Whether a wall face is fabric (compliant); the bottom shelf is rigid.
bool IsFabric(WallFace face);

/// The rest shape of each wall: the nominal n x n grid displaced by its bulge.
std::array<TriangleMesh, kNumWallFaces> RestWalls(
    const PodGeometry& pod, int nodes, const std::array<BulgeField, kNumWallFaces>& bulges);

struct SettleResult {
  bool at_rest = false;
  int steps = 0;
  std::string rejection;       ///< empty when the scene is acceptable
  double max_penetration = 0;  ///< deepest penetration found among items, floor, lip, walls (m)
};

/// Runs gravity settling. On return `items[i].X_BI` and `walls` hold the settled
/// state. Deterministic: the same inputs give bit-identical results.
SettleResult Settle(const SceneConfig& config, const PodGeometry& pod,
                    std::vector<SceneItem>* items, std::array<TriangleMesh, kNumWallFaces>* walls);

/// Deepest penetration (m, >= 0) of any item vertex through a wall surface, measured
/// along the wall's outward normal against the triangle under the vertex.
double WallPenetration(const std::vector<TriangleMesh>& items_B,
                       const std::array<TriangleMesh, kNumWallFaces>& walls);

}  // namespace stowsim::sim::internal
