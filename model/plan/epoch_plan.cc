#include "model/plan/epoch_plan.h"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>

#include "core/voxel_grid.h"

namespace stowsim::model {
namespace {

uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

}  // namespace

SampleAugment DrawAugment(Rng* rng) {
  SampleAugment a;
  a.pattern = static_cast<int>(rng->UniformInt(1, 7));
  a.flip = rng->Bernoulli(0.5);
  return a;
}

bool IsValidationEpisode(uint64_t episode, double fraction) {
  return static_cast<double>(SplitMix64(episode ^ 0x73706c6974ull) >> 11) * 0x1.0p-53 < fraction;
}

EpisodeSplit SplitEpisodes(const SampleSource& source, double val_fraction) {
  EpisodeSplit split;
  for (size_t i = 0; i < source.size(); ++i) {
    (IsValidationEpisode(source.episode(i), val_fraction) ? split.validation : split.train)
        .push_back(i);
  }
  return split;
}

std::vector<PlannedSample> PlanEpoch(const SampleSource& source, const std::vector<size_t>& train,
                                     uint64_t seed, int epoch, bool all_patterns) {
  Rng rng(Rng::DeriveSeed(seed, 1000 + static_cast<uint64_t>(epoch)));
  std::map<size_t, std::vector<size_t>> blocks;
  for (size_t i : train) blocks[source.block(i)].push_back(i);
  std::vector<std::vector<size_t>> order;
  for (auto& [block, members] : blocks) order.push_back(std::move(members));
  auto shuffle = [&](auto* v) {
    for (size_t i = v->size(); i > 1; --i) {
      std::swap((*v)[i - 1],
                (*v)[static_cast<size_t>(rng.UniformInt(0, static_cast<int64_t>(i) - 1))]);
    }
  };
  shuffle(&order);
  std::vector<PlannedSample> plan;
  for (auto& members : order) {
    shuffle(&members);
    for (size_t i : members) {
      SampleAugment a = DrawAugment(&rng);
      if (!all_patterns) a.pattern = kBladeOnly;
      plan.push_back({i, a});
    }
  }
  return plan;
}

template <typename T>
void FillVoxelSample(const VoxelSample& s, const SampleAugment& a, T* input, T* target, T* mask) {
  const std::vector<uint8_t>* channels[3] = {&s.occupy, &s.object, &s.blade};
  for (int c = 0; c < 3; ++c) {
    if (channels[c]->size() != static_cast<size_t>(kVoxelCount)) {
      throw std::invalid_argument("MakeBatch: episode " + std::to_string(s.episode) + " channel " +
                                  std::to_string(c) + " holds " +
                                  std::to_string(channels[c]->size()) + " bytes, must hold 32^3");
    }
    const bool masked = (a.pattern >> c) & 1;
    mask[c] = masked ? T{1} : T{0};
    T* t = target + c * kVoxelCount;
    T* o = input + c * kVoxelCount;
    T* m = input + (3 + c) * kVoxelCount;
    const uint8_t* src = channels[c]->data();
    for (int ix = 0; ix < kVoxels; ++ix) {
      for (int iy = 0; iy < kVoxels; ++iy) {
        const int sy = a.flip ? MirrorY(iy) : iy;
        for (int iz = 0; iz < kVoxels; ++iz) {
          t[VoxelIndex(ix, iy, iz)] = src[VoxelIndex(ix, sy, iz)] ? T{1} : T{0};
        }
      }
    }
    if (masked) {
      std::fill(o, o + kVoxelCount, T{0});
      std::fill(m, m + kVoxelCount, T{1});
    } else {
      std::copy(t, t + kVoxelCount, o);
      std::fill(m, m + kVoxelCount, T{0});
    }
  }
}

template void FillVoxelSample<float>(const VoxelSample&, const SampleAugment&, float*, float*,
                                     float*);
template void FillVoxelSample<uint8_t>(const VoxelSample&, const SampleAugment&, uint8_t*, uint8_t*,
                                       uint8_t*);

}  // namespace stowsim::model
