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

namespace stowsim::generator {

constexpr int kPredictionSchemaVersion = 1;

/// One predicted blade placement and the method's own score for it (higher is
/// better; only its order matters).
struct PredictedPlacement {
  BladePlacement placement;
  double score = 0;
};

/// A method's output for one episode: the top K placements, best first, and
/// (optionally) up to 100 candidates for the multi-modality metrics.
struct EpisodePrediction {
  uint64_t episode = 0;      ///< dataset index of the episode
  std::string content_hash;  ///< the episode's content hash (dataset.h); empty = not checked
  std::vector<PredictedPlacement> top_k;       ///< size <= PredictionFile::k, best first
  std::vector<PredictedPlacement> candidates;  ///< size <= PredictionFile::candidates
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
  std::vector<EpisodePrediction> episodes;  ///< sorted by episode index, no duplicates
};

/// Writes atomically (temporary name, then rename). Asserts the file is valid
/// in the sense of ReadPredictions.
void WritePredictions(const std::string& path, const PredictionFile& predictions);

/// Reads and validates a prediction file. The optional root attributes
/// `inputs` and `inference_ms` read as "" and NaN (unknown) when absent.
/// Throws InputError naming the file, the episode and the field for: not HDF5
/// or truncated, not a prediction file, an unknown schema version, a NaN or
/// infinite number, a quaternion whose norm is not within 1e-3 of 1, a negative
/// extension, more than k top placements or more candidates than declared, a
/// duplicate episode, or an `inference_ms` that is not a finite number >= 0.
PredictionFile ReadPredictions(const std::string& path);

}  // namespace stowsim::generator
