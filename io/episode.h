#pragma once
/// @file One labelled episode: observation, scene, production label, affordance set.
///
/// Bin frame B throughout (DESIGN.md §3). Blade placements use the straight
/// parameterisation of core/blade.h (StraightPlacement): root at x = kRootX,
/// lateral position y, height z, roll about the insertion axis, extension b.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/blade.h"
#include "sim/scene.h"
#include "validator/replay.h"
#include "validator/static_cost.h"

namespace stowsim::io {

using validator::Strategy;

/// One motion primitive of an executed trajectory (DESIGN.md §4) and the blade
/// placement at its end (validator/trajectory.h; stored by name, docs/dataset.md).
using validator::TrajectoryStep;

/// One valid blade line of the true affordance set: the placement
/// StraightPlacement(kRootX, y, z, roll, extension) has C_total = cost < 1.0
/// under `strategy`, and so does every extension on the 1 cm grid in
/// [extension_min, extension_max] (the valid run containing `extension`).
struct Affordance {
  Strategy strategy = Strategy::kDirect;
  double y = 0, z = 0, roll = 0;  ///< m, m, rad
  double extension = 0;           ///< the lowest-cost extension of the run (m)
  double extension_min = 0, extension_max = 0;
  double cost = 0;  ///< C_total at `extension` (cm)
  int mode = -1;    ///< DBSCAN cluster of the tip position; -1 = noise
};

/// What perception made of the observation alone (perception/): the fitted
/// walls, the reconstructed objects, and the voxel channels of DESIGN.md §3
/// (32^3 each, [x][y][z] C order, core/voxel_grid.h; values 0 or 1).
struct EpisodePerception {
  std::array<TriangleMesh, kNumWallFaces> walls;  ///< fitted wall grids (NominalWall topology)
  std::vector<TriangleMesh> objects;              ///< closed meshes in B
  std::vector<int> object_ids;                    ///< mask id of each object
  std::vector<uint8_t> occupy;                    ///< O_occupy: walls and objects
  std::vector<uint8_t> object;                    ///< O_object: objects only
  std::vector<uint8_t> blade;  ///< O_blade of the executed critical pose (the target)
};

struct Episode {
  uint64_t index = 0;  ///< position in the dataset (0-based)
  uint64_t seed = 0;   ///< scene seed; regenerates the episode bit for bit
  sim::Scene scene;    ///< pod, settled walls, items, camera (K, X_BC), light, GCU
  cv::Mat rgb;         ///< CV_8UC3, BGR
  cv::Mat depth;       ///< CV_32FC1, metres along the optical axis, as observed (noisy)
  cv::Mat mask;        ///< CV_8UC1 instance ids (sim/pod.h)
  Strategy strategy = Strategy::kDirect;
  std::vector<TrajectoryStep> trajectory;
  int critical_step = 0;       ///< index into trajectory of the critical pose
  double production_cost = 0;  ///< C_total of the critical pose (cm)
  std::vector<Affordance> affordances;
  std::optional<EpisodePerception> perception;  ///< absent until perception has run
  /// Outcome of replaying `trajectory` in physics (validator/replay.h; the shard group replay/);
  /// absent when generated with --no-replay. Failed ones form the "challenging" split.
  std::optional<validator::ReplayResult> replay;
  std::string content_hash;  ///< 32 hex digits, XXH3-128 of the stored content

  const TrajectoryStep& critical() const { return trajectory.at(critical_step); }
};

}  // namespace stowsim::io
