#include "model/batch.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "core/voxel_grid.h"

namespace stowsim::model {

SampleAugment DrawAugment(Rng* rng) {
  SampleAugment a;
  a.pattern = static_cast<int>(rng->UniformInt(1, 7));
  a.flip = rng->Bernoulli(0.5);
  return a;
}

Batch MakeBatch(const std::vector<VoxelSample>& samples,
                const std::vector<SampleAugment>& augment) {
  const int64_t n = static_cast<int64_t>(samples.size());
  Batch b;
  b.input = torch::zeros({n, kTensorChannels, kVoxels, kVoxels, kVoxels});
  b.target = torch::zeros({n, 3, kVoxels, kVoxels, kVoxels});
  b.mask = torch::zeros({n, 3});
  float* in = b.input.data_ptr<float>();
  float* tg = b.target.data_ptr<float>();
  float* mk = b.mask.data_ptr<float>();
  for (int64_t i = 0; i < n; ++i) {
    const VoxelSample& s = samples[i];
    const SampleAugment& a = augment.at(i);
    const std::vector<uint8_t>* channels[3] = {&s.occupy, &s.object, &s.blade};
    for (int c = 0; c < 3; ++c) {
      if (channels[c]->size() != static_cast<size_t>(kVoxelCount)) {
        throw std::invalid_argument("MakeBatch: episode " + std::to_string(s.episode) +
                                    " channel " + std::to_string(c) + " holds " +
                                    std::to_string(channels[c]->size()) + " bytes, must hold 32^3");
      }
      const bool masked = (a.pattern >> c) & 1;
      mk[i * 3 + c] = masked ? 1.0f : 0.0f;
      float* t = tg + (i * 3 + c) * kVoxelCount;
      float* o = in + (i * kTensorChannels + c) * kVoxelCount;
      float* m = in + (i * kTensorChannels + 3 + c) * kVoxelCount;
      const uint8_t* src = channels[c]->data();
      for (int ix = 0; ix < kVoxels; ++ix) {
        for (int iy = 0; iy < kVoxels; ++iy) {
          const int sy = a.flip ? MirrorY(iy) : iy;
          for (int iz = 0; iz < kVoxels; ++iz) {
            t[VoxelIndex(ix, iy, iz)] = src[VoxelIndex(ix, sy, iz)] ? 1.0f : 0.0f;
          }
        }
      }
      if (masked) {
        std::fill(m, m + kVoxelCount, 1.0f);
      } else {
        std::copy(t, t + kVoxelCount, o);
      }
    }
  }
  return b;
}

torch::Tensor FlipY(const torch::Tensor& t) { return torch::flip(t, {-2}); }

}  // namespace stowsim::model
