#pragma once
/// @file Prediction files: any method's blade placements for the episodes of a
/// dataset, in the format stowsim evaluates (schema in docs/predictions.md).
///
/// One HDF5 file per method and dataset. Placements are in the bin frame B
/// (DESIGN.md §3): root pose P as [x, y, z, qw, qx, qy, qz] and extension b (m).
/// Episodes are named by their dataset index and carry the content hash of the
/// episode they were made from, so a file made for another dataset is caught.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/blade.h"

namespace stowsim::io {

constexpr int kPredictionSchemaVersion = 1;
/// The most top placements (k) and candidates per episode a prediction file
/// may hold: what `stowsim predict --k` and `--candidates` allow. The reader
/// refuses larger claims by name before it reads their arrays.
constexpr int kMaxPredictionK = 1000;
constexpr int kMaxPredictionCandidates = 10000;

/// One predicted blade placement and the method's own score for it (higher is
/// better; only its order matters).
struct PredictedPlacement {
  BladePlacement placement;
  double score = 0;
};

/// A method's output for one episode: the top K placements, best first,
/// (optionally) up to 100 candidates for the multi-modality metrics, and
/// (optionally) the method's predicted blade occupancy.
struct EpisodePrediction {
  uint64_t episode = 0;      ///< dataset index of the episode
  std::string content_hash;  ///< the episode's content hash (dataset.h); empty = not checked
  std::vector<PredictedPlacement> top_k;       ///< size <= PredictionFile::k, best first
  std::vector<PredictedPlacement> candidates;  ///< size <= PredictionFile::candidates
  /// The predicted blade occupancy Ô_blade thresholded at 0.5: kVoxelCount
  /// values, each 0 or 1, in the voxel order of core/voxel_grid.h (the layout
  /// of the dataset's perception/voxels/blade channel). Empty = the method
  /// gives none. Within one file every episode has it or none does.
  std::vector<uint8_t> blade_occupancy;
};

struct PredictionFile {
  std::string method;  ///< name shown in reports, e.g. "VulcanVoxel"
  int k = 5;           ///< the K of top_k every episode was asked for
  int candidates = 100;
  std::string dataset;  ///< free text: the dataset the predictions were made for
  /// Free text: what the method takes and gives, e.g. "RGB → pose" ("" = unknown).
  std::string inputs;
  /// The writer's measured mean wall time of inference per episode (network
  /// and pose extraction, no file I/O), in ms; NaN = unknown.
  double inference_ms = std::numeric_limits<double>::quiet_NaN();
  /// For a distilled student: the method name of its teacher, e.g.
  /// "VulcanVoxel" ("" = not a student). Must differ from `method`.
  std::string teacher;
  std::vector<EpisodePrediction> episodes;  ///< sorted by episode index, no duplicates
};

/// Whether the file's episodes carry blade occupancy (then all of them do; a
/// file without episodes has none).
bool HasBladeOccupancy(const PredictionFile& predictions);

/// Writes atomically (temporary name, then rename). Throws
/// std::invalid_argument unless the file is valid in the sense of
/// ReadPredictions, and when some episodes have blade occupancy and others
/// none or an occupancy is not kVoxelCount values.
void WritePredictions(const std::string& path, const PredictionFile& predictions);

/// Reads and validates a prediction file. The optional root attributes
/// `inputs`, `inference_ms` and `teacher` read as "", NaN (unknown) and ""
/// when absent; an absent `blade_occupancy` dataset reads as empty occupancy
/// in every episode. Throws InputError naming the file, the episode and the
/// field for: not HDF5 or truncated, not a prediction file, an unknown schema
/// version, a NaN or infinite number, a quaternion whose norm is not within
/// 1e-3 of 1, a negative extension, more than k top placements or more
/// candidates than declared, a duplicate episode, an `inference_ms` that is
/// not a finite number >= 0, a `teacher` that is not a string or names the
/// file's own method, a `blade_occupancy` that is not episodes x 32 x 32 x 32
/// integers, or an occupancy value other than 0 or 1.
PredictionFile ReadPredictions(const std::string& path);

}  // namespace stowsim::io
