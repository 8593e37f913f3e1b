#pragma once
/// @file What the trainer reads: the three occupancy channels of one episode.
///
/// model/ never reads HDF5 (DESIGN.md §2); the apps layer implements
/// SampleSource over io/dataset.h and the tests over synthetic scenes.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/blade.h"

namespace stowsim::model {

/// Side of the square RGB crop the RGB baseline sees (pixels).
constexpr int kRgbCropSize = 128;
/// Points the point-cloud baseline sees per scene.
constexpr int kPointCount = 2048;

/// What a method learns from for one episode, in the bin frame B. A method
/// reads only what it needs (MethodInfo, model/method.h); a source may leave
/// the other fields empty.
///  - occupy, object, blade: the occupancy channels, kVoxelCount bytes each (0
///    or 1) in VoxelIndex order ([x][y][z], core/voxel_grid.h);
///  - rgb: the field-of-view crop (perception/field_of_view.h), kRgbCropSize²
///    pixels, row-major, 3 bytes each in R, G, B order; its columns run toward
///    -y of B, so a horizontal flip mirrors B in y;
///  - points: kPointCount back-projected points in B (m), x y z each;
///  - production: the executed critical pose (the production label);
///  - camera_B: the camera centre in B (the translation of X_BC), which
///    places the RGB crop's rays in the voxel box (model/lifting.h);
///  - teacher: a teacher's Ô_blade for the student (model/student.h),
///    kVoxelCount bytes in VoxelIndex order, probability × 255 rounded.
struct VoxelSample {
  uint64_t episode = 0;      ///< dataset index
  std::string content_hash;  ///< the episode's content hash ("" if unknown)
  std::vector<uint8_t> occupy, object, blade;
  std::vector<uint8_t> rgb;
  std::vector<float> points;
  BladePlacement production;
  bool has_production = false;
  Eigen::Vector3d camera_B = Eigen::Vector3d::Zero();
  bool has_camera = false;
  std::vector<uint8_t> teacher;
};

/// A random-access list of samples. Get() may be slow (a file read) and is
/// called from the trainer's loader thread only, one call at a time.
class SampleSource {
 public:
  virtual ~SampleSource() = default;
  virtual size_t size() const = 0;
  /// The dataset index of sample i, cheap (used for the train/validation split).
  virtual uint64_t episode(size_t i) const = 0;
  /// Samples with the same block are stored together (one shard); the trainer
  /// visits the blocks in a shuffled order and the samples of a block together,
  /// so a source that caches one block reads each block once per epoch.
  virtual size_t block(size_t /*i*/) const { return 0; }
  /// Sample i. Throws InputError on unreadable or malformed data.
  virtual VoxelSample Get(size_t i) const = 0;
};

/// A SampleSource over samples held in memory (tests, small data sets).
class MemorySampleSource : public SampleSource {
 public:
  explicit MemorySampleSource(std::vector<VoxelSample> samples) : samples_(std::move(samples)) {}
  size_t size() const override { return samples_.size(); }
  uint64_t episode(size_t i) const override { return samples_.at(i).episode; }
  VoxelSample Get(size_t i) const override { return samples_.at(i); }

 private:
  std::vector<VoxelSample> samples_;
};

}  // namespace stowsim::model
