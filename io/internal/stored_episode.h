#pragma once
/// @file An episode in the file's representation, and the conversions to and
/// from io::Episode.
///
/// StoredEpisode holds everything stored for one episode except its hash, as
/// the file has it (poses as 7 numbers, meshes as flat tables, the scene as
/// JSON text) but with images in memory order (BGR). The content hash is taken
/// over this struct (shard_schema.h), and the reader rebuilds it from the
/// file's bytes, so verification never depends on a pose or JSON round trip.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "io/episode.h"
#include "validator/replay.h"

namespace stowsim::io::internal {

/// One row of the `affordances` table, as a C struct for the compound type.
struct AffordanceRow {
  int8_t strategy = 0;
  double y = 0, z = 0, roll = 0, extension = 0, extension_min = 0, extension_max = 0, cost = 0;
  int32_t mode = 0;
};

/// The `perception/` group.
struct StoredPerception {
  std::vector<double> wall_nodes;  ///< 5 x n^2 x 3
  std::vector<double> vertices;    ///< V x 3, all objects
  std::vector<int32_t> triangles;  ///< F x 3, indices into each object's own vertices
  std::vector<int32_t> vertex_count, triangle_count, object_id;  ///< per object
  std::vector<uint8_t> occupy, object, blade;                    ///< 32^3 each
};

struct StoredEpisode {
  uint64_t index = 0, seed = 0;
  // Observation: BGR CV_8UC3, CV_32FC1, CV_8UC1 (or all empty).
  cv::Mat rgb, depth, mask;
  // Scene, and numeric copies of it for h5py users (derived from the scene).
  std::array<double, 9> K{};
  std::array<double, 7> X_BC{};
  std::string scene_json;
  std::vector<double> item_pose, item_scale;  ///< N x 7, N x 3
  std::vector<std::string> item_mesh, item_family;
  std::vector<double> wall_nodes;  ///< 5 x n^2 x 3
  double gcu = 0;
  int32_t rejections = 0;
  // Production label.
  int32_t strategy = 0;
  std::vector<std::string> primitive;
  std::vector<double> trajectory_pose, trajectory_extension;  ///< T x 7, T
  int32_t critical_step = 0;
  double production_cost = 0;
  std::vector<AffordanceRow> affordances;
  // Optional groups.
  std::optional<StoredPerception> perception;
  std::optional<validator::ReplayResult> replay;  ///< stored member by member
};

/// Trajectory step `t` of `s` as a placement: trajectory/pose row t
/// ([x, y, z, qw, qx, qy, qz], PoseFromArray) and trajectory/extension[t].
/// `t` must be < the number of steps (an assert).
BladePlacement StoredPlacement(const StoredEpisode& s, size_t t);

/// The stored form of an episode. Throws std::invalid_argument when the
/// episode cannot be stored (wrong image types, ragged wall grids, …).
StoredEpisode Store(const Episode& episode);

/// The episode of a stored form read from `file`'s group `group` (for
/// messages), with content hash `hash`. Throws InputError for a scene JSON or
/// mesh table that does not make an episode.
Episode Rebuild(const std::string& file, const std::string& group, StoredEpisode s,
                std::string hash);

}  // namespace stowsim::io::internal
