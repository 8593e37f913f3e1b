#include "model/batch.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "core/voxel_grid.h"
#include "model/lifting.h"
#include "model/pose_codec.h"

namespace stowsim::model {

namespace {

/// Whether every sample carries a modality (true), none does (false); a mix throws.
bool AllOrNone(const std::vector<VoxelSample>& samples, const char* what,
               bool (*has)(const VoxelSample&)) {
  size_t count = 0;
  for (const VoxelSample& s : samples) count += has(s) ? 1 : 0;
  if (count != 0 && count != samples.size()) {
    throw std::invalid_argument(std::string("MakeBatch: ") + what + " in " + std::to_string(count) +
                                " of " + std::to_string(samples.size()) +
                                " samples; a batch needs all or none");
  }
  return count > 0;
}

void FillVoxels(const std::vector<VoxelSample>& samples, const std::vector<SampleAugment>& augment,
                Batch* b) {
  const int64_t n = static_cast<int64_t>(samples.size());
  // FillVoxelSample writes every value.
  b->input = torch::empty({n, kTensorChannels, kVoxels, kVoxels, kVoxels});
  b->target = torch::empty({n, 3, kVoxels, kVoxels, kVoxels});
  b->mask = torch::empty({n, 3});
  float* in = b->input.data_ptr<float>();
  float* tg = b->target.data_ptr<float>();
  float* mk = b->mask.data_ptr<float>();
  for (int64_t i = 0; i < n; ++i) {
    FillVoxelSample(samples[i], augment.at(i), in + i * kTensorChannels * kVoxelCount,
                    tg + i * 3 * kVoxelCount, mk + i * 3);
  }
}

void FillRgb(const std::vector<VoxelSample>& samples, const std::vector<SampleAugment>& augment,
             Batch* b) {
  const int64_t n = static_cast<int64_t>(samples.size()), size = kRgbCropSize;
  b->rgb = torch::empty({n, 3, size, size});
  float* out = b->rgb.data_ptr<float>();
  for (int64_t i = 0; i < n; ++i) {
    const VoxelSample& s = samples[i];
    if (s.rgb.size() != static_cast<size_t>(size * size * 3)) {
      throw std::invalid_argument("MakeBatch: episode " + std::to_string(s.episode) +
                                  " rgb holds " + std::to_string(s.rgb.size()) +
                                  " bytes, must hold " + std::to_string(size * size * 3));
    }
    const bool flip = augment.at(i).flip;
    for (int64_t r = 0; r < size; ++r) {
      for (int64_t c = 0; c < size; ++c) {
        const uint8_t* px = &s.rgb[(r * size + (flip ? size - 1 - c : c)) * 3];
        for (int64_t ch = 0; ch < 3; ++ch) {
          out[((i * 3 + ch) * size + r) * size + c] = px[ch] / 255.0f - 0.5f;
        }
      }
    }
  }
}

void FillPoints(const std::vector<VoxelSample>& samples, const std::vector<SampleAugment>& augment,
                Batch* b) {
  const int64_t n = static_cast<int64_t>(samples.size());
  b->points = torch::empty({n, kPointCount, 3});
  float* out = b->points.data_ptr<float>();
  for (int64_t i = 0; i < n; ++i) {
    const VoxelSample& s = samples[i];
    if (s.points.size() != static_cast<size_t>(kPointCount * 3)) {
      throw std::invalid_argument("MakeBatch: episode " + std::to_string(s.episode) +
                                  " points holds " + std::to_string(s.points.size()) +
                                  " floats, must hold " + std::to_string(kPointCount * 3));
    }
    const float sign = augment.at(i).flip ? -1.0f : 1.0f;
    for (int64_t p = 0; p < kPointCount; ++p) {
      const Eigen::Vector3f q = NormalisePoint(
          Eigen::Vector3f(s.points[p * 3], sign * s.points[p * 3 + 1], s.points[p * 3 + 2]));
      for (int k = 0; k < 3; ++k) out[(i * kPointCount + p) * 3 + k] = q[k];
    }
  }
}

void FillPose(const std::vector<VoxelSample>& samples, const std::vector<SampleAugment>& augment,
              Batch* b) {
  const int64_t n = static_cast<int64_t>(samples.size());
  b->pose = torch::empty({n, kPoseDims});
  float* out = b->pose.data_ptr<float>();
  for (int64_t i = 0; i < n; ++i) {
    const BladePlacement& p = samples[i].production;
    const PoseVector v = EncodePose(augment.at(i).flip ? MirrorPlacementY(p) : p);
    std::copy(v.begin(), v.end(), out + i * kPoseDims);
  }
}

void FillTeacher(const std::vector<VoxelSample>& samples, const std::vector<SampleAugment>& augment,
                 Batch* b) {
  const int64_t n = static_cast<int64_t>(samples.size());
  b->teacher = torch::empty({n, 1, kVoxels, kVoxels, kVoxels});
  float* out = b->teacher.data_ptr<float>();
  for (int64_t i = 0; i < n; ++i) {
    const VoxelSample& s = samples[i];
    if (s.teacher.size() != static_cast<size_t>(kVoxelCount)) {
      throw std::invalid_argument("MakeBatch: episode " + std::to_string(s.episode) +
                                  " teacher holds " + std::to_string(s.teacher.size()) +
                                  " bytes, must hold 32^3");
    }
    const bool flip = augment.at(i).flip;
    float* t = out + i * kVoxelCount;
    for (int ix = 0; ix < kVoxels; ++ix) {
      for (int iy = 0; iy < kVoxels; ++iy) {
        const int sy = flip ? MirrorY(iy) : iy;
        for (int iz = 0; iz < kVoxels; ++iz) {
          t[VoxelIndex(ix, iy, iz)] = s.teacher[VoxelIndex(ix, sy, iz)] / 255.0f;
        }
      }
    }
  }
}

void FillLifting(const std::vector<VoxelSample>& samples, const std::vector<SampleAugment>& augment,
                 Batch* b) {
  const int64_t n = static_cast<int64_t>(samples.size());
  b->lift = torch::empty({n, kLiftCells}, torch::kInt64);
  b->lift_features = torch::empty({n, kLiftFeatures, kLiftGrid, kLiftGrid, kLiftGrid});
  int64_t* patch = b->lift.data_ptr<int64_t>();
  float* features = b->lift_features.data_ptr<float>();
  for (int64_t i = 0; i < n; ++i) {
    Eigen::Vector3d o = samples[i].camera_B;
    if (augment.at(i).flip) o.y() = -o.y();
    const Lifting l = LiftVoxelBox(o);
    std::copy(l.patch.begin(), l.patch.end(), patch + i * kLiftCells);
    std::copy(l.features.begin(), l.features.end(), features + i * kLiftFeatures * kLiftCells);
  }
}

}  // namespace

Batch MakeBatch(const std::vector<VoxelSample>& samples,
                const std::vector<SampleAugment>& augment) {
  if (augment.size() != samples.size()) {
    throw std::invalid_argument("MakeBatch: " + std::to_string(augment.size()) +
                                " augmentations for " + std::to_string(samples.size()) +
                                " samples");
  }
  Batch b;
  const bool voxels = samples.empty() || AllOrNone(samples, "voxels", [](const VoxelSample& s) {
                        return !s.occupy.empty() || !s.object.empty() || !s.blade.empty();
                      });
  if (voxels) FillVoxels(samples, augment, &b);
  if (AllOrNone(samples, "rgb", [](const VoxelSample& s) { return !s.rgb.empty(); })) {
    FillRgb(samples, augment, &b);
  }
  if (AllOrNone(samples, "points", [](const VoxelSample& s) { return !s.points.empty(); })) {
    FillPoints(samples, augment, &b);
  }
  if (AllOrNone(samples, "production pose",
                [](const VoxelSample& s) { return s.has_production; })) {
    FillPose(samples, augment, &b);
  }
  if (AllOrNone(samples, "teacher", [](const VoxelSample& s) { return !s.teacher.empty(); })) {
    FillTeacher(samples, augment, &b);
  }
  if (AllOrNone(samples, "camera", [](const VoxelSample& s) { return s.has_camera; })) {
    FillLifting(samples, augment, &b);
  }
  return b;
}

Batch ToDevice(const Batch& batch, const torch::Device& device) {
  auto to = [&](const torch::Tensor& t) { return t.defined() ? t.to(device) : t; };
  return {to(batch.input),         to(batch.target), to(batch.mask),    to(batch.rgb),
          to(batch.points),        to(batch.pose),   to(batch.teacher), to(batch.lift),
          to(batch.lift_features), batch.first_row,  batch.global_rows};
}

int64_t BatchRows(const Batch& batch) {
  for (const torch::Tensor* t : {&batch.mask, &batch.pose, &batch.rgb, &batch.points}) {
    if (t->defined()) return t->size(0);
  }
  return 0;
}

torch::Tensor FlipY(const torch::Tensor& t) { return torch::flip(t, {-2}); }

}  // namespace stowsim::model
