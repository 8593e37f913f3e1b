#pragma once
/// @file Initial item placement: non-overlapping poses inside the pod, before physics.

#include <array>
#include <vector>

#include "core/rng.h"
#include "sim/internal/wall_bulge.h"
#include "sim/pod.h"
#include "sim/scene.h"
#include "sim/scene_config.h"

namespace stowsim::sim::internal {

/// Places items on a height map of the pod floor: each item's rotated bounding
/// box rests on the highest point under its footprint, clear of the walls
/// (including their inward bulges) and below the top. "random" packing picks the
/// lowest of a few random spots, "dense" the lowest, deepest, most lateral spot
/// on a 5 mm grid, largest items first, keeping `gaps` gaps free (dense only:
/// items.gaps). Returns the items with X_BI set; fewer than drawn if the pod
/// fills up.
std::vector<SceneItem> SpawnItems(const SceneConfig& config, const PodGeometry& pod,
                                  const std::array<BulgeField, kNumWallFaces>& bulges, int gaps,
                                  Rng& rng);

/// How many gaps a dense pod keeps (items.gaps: none with 1 - probability,
/// else count), drawn once per scene: drawn per packing attempt, the GCU range
/// would keep the packings with fewer gaps, which fill more of the pod.
int GapCount(const SceneConfig& config, Rng& rng);

}  // namespace stowsim::sim::internal
