#include "apps/method_inputs.h"

#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/rng.h"
#include "generator/perceive.h"
#include "perception/backproject.h"
#include "perception/field_of_view.h"

namespace stowsim::apps {

io::InputParts PartsFor(const model::MethodInfo& method, bool training) {
  io::InputParts parts;
  parts.images = method.rgb || method.points;
  parts.voxels = method.voxels || (training && method.teacher);
  return parts;
}

io::EpisodeInputs InputsOf(const io::Episode& ep) {
  io::EpisodeInputs in;
  in.index = ep.index;
  in.content_hash = ep.content_hash;
  in.strategy = ep.strategy;
  in.critical = ep.critical().placement;
  in.rgb = ep.rgb;
  in.depth = ep.depth;
  in.mask = ep.mask;
  in.intrinsics = ep.scene.intrinsics;
  in.intrinsics.width = ep.rgb.cols;
  in.intrinsics.height = ep.rgb.rows;
  in.X_BC = ep.scene.X_BC;
  if (ep.perception) {
    in.occupy = ep.perception->occupy;
    in.object = ep.perception->object;
    in.blade = ep.perception->blade;
  }
  return in;
}

model::VoxelSample SampleFor(const io::EpisodeInputs& e, const model::MethodInfo& method,
                             bool training) {
  model::VoxelSample s;
  s.episode = e.index;
  s.content_hash = e.content_hash;
  s.production = e.critical;
  s.has_production = true;
  if (method.camera) {
    s.camera_B = e.X_BC.translation();
    s.has_camera = true;
  }
  if (PartsFor(method, training).voxels) {
    s.occupy = e.occupy;
    s.object = e.object;
    s.blade = e.blade;
  }
  if (method.rgb) {
    cv::Mat crop = perception::FieldOfViewCrop(e.rgb, e.intrinsics, e.X_BC, model::kRgbCropSize),
            rgb;
    cv::cvtColor(crop, rgb, cv::COLOR_BGR2RGB);
    s.rgb.assign(rgb.data, rgb.data + rgb.total() * 3);
  }
  if (method.points) {
    const std::vector<Eigen::Vector3f> points =
        perception::FieldOfViewPoints(perception::BackProject(generator::ObservationOf(e)),
                                      model::kPointCount, Rng::DeriveSeed(e.index, 0x7063));
    s.points.reserve(model::kPointCount * 3);
    for (int i = 0; i < model::kPointCount; ++i) {
      const Eigen::Vector3f p = points.empty() ? Eigen::Vector3f(0.15f, 0.0f, 0.15f) : points[i];
      s.points.insert(s.points.end(), {p.x(), p.y(), p.z()});
    }
  }
  return s;
}

ShardSampleSource::ShardSampleSource(const std::vector<std::string>& dirs,
                                     const model::MethodInfo& method, bool training)
    : method_(method), training_(training), index_(io::OpenDatasets(dirs)) {}

model::VoxelSample ShardSampleSource::Get(size_t i) const {
  const io::DatasetIndex::Entry& e = index_.entries.at(i);
  const bool keep = method_.rgb || method_.points;
  std::lock_guard<std::mutex> lock(mutex_);
  if (keep) {
    const auto it = kept_.find(i);
    if (it != kept_.end()) return it->second;
  }
  if (cached_shard_ != e.shard) {
    cached_.clear();
    for (const io::EpisodeInputs& in :
         io::ReadShardInputs(index_.shards[e.shard].path, PartsFor(method_, training_))) {
      cached_.push_back(SampleFor(in, method_, training_));
    }
    cached_shard_ = e.shard;
  }
  if (e.position >= cached_.size() || cached_[e.position].episode != e.episode) {
    ThrowInputError(index_.shards[e.shard].path, "episodes", std::to_string(e.episode),
                    "the shard changed while training read it");
  }
  if (keep) kept_[i] = cached_[e.position];
  return cached_[e.position];
}

}  // namespace stowsim::apps
