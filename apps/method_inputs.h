#pragma once
// What each method of model/method.h reads from a dataset: the apps layer
// turns stored episodes (io/dataset.h) into model::VoxelSample, since
// model/ reads no HDF5 and links no perception (DESIGN.md §2).

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "io/dataset.h"
#include "model/method.h"
#include "model/plan/sample_source.h"

namespace stowsim::apps {

/// The dataset parts `method` needs: images for the RGB and point-cloud
/// methods, perception voxels for the voxel methods, and for training a
/// student (MethodInfo::teacher) the voxels too (its true O_blade).
io::InputParts PartsFor(const model::MethodInfo& method, bool training = false);

/// The inputs of an episode already read whole (a Python Episode, a scene
/// just generated): what ReadShardInputs gives for it, with the images and,
/// when it has perception, the voxels.
io::EpisodeInputs InputsOf(const io::Episode& episode);

/// One episode as `method` sees it: the voxel channels (voxel methods); the
/// 128² field-of-view crop in RGB order (perception::FieldOfViewCrop); the
/// kPointCount back-projected points in the voxel box
/// (perception::FieldOfViewPoints, drawn with a seed derived from the episode
/// index; a view with no point in the box gives the box centre repeated);
/// the camera centre (the translation of X_BC) for the methods that read it;
/// always the production label. `training` as for PartsFor.
model::VoxelSample SampleFor(const io::EpisodeInputs& episode, const model::MethodInfo& method,
                             bool training = false);

/// The episodes of one or more dataset directories as a model::SampleSource:
/// indexed once with io::OpenDatasets, read one shard at a time with
/// ReadShardInputs (the last shard read is cached; the trainer visits a
/// shard's samples together). The image methods keep every sample once made
/// (a crop and points are ~75 kB; recomputing them each epoch would cost more
/// than training on them). Datasets made with different seeds reuse episode
/// indices; the validation split hashes the index, so such episodes share
/// their side of the split, and the split stays disjoint.
class ShardSampleSource : public model::SampleSource {
 public:
  /// `training`: the samples a trainer needs (PartsFor).
  ShardSampleSource(const std::vector<std::string>& dirs, const model::MethodInfo& method,
                    bool training = true);
  size_t size() const override { return index_.entries.size(); }
  uint64_t episode(size_t i) const override { return index_.entries.at(i).episode; }
  size_t block(size_t i) const override { return index_.entries.at(i).shard; }
  model::VoxelSample Get(size_t i) const override;
  /// The shards and episodes read (with each shard's data version).
  const io::DatasetIndex& index() const { return index_; }

 private:
  const model::MethodInfo& method_;
  bool training_;
  io::DatasetIndex index_;
  mutable std::mutex mutex_;
  mutable size_t cached_shard_ = static_cast<size_t>(-1);
  mutable std::vector<model::VoxelSample> cached_;
  mutable std::map<size_t, model::VoxelSample> kept_;  ///< by entry, image methods only
};

}  // namespace stowsim::apps
