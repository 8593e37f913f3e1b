// Masking and batch assembly: the 7 patterns, zeroed channels, mask channels, flips.
#include "model/batch.h"

#include <set>

#include <gtest/gtest.h>

#include "core/voxel_grid.h"
#include "tests/model/synthetic.h"

namespace stowsim::model {
namespace {

TEST(BatchTest, AllSevenPatternsAppearAndNoOther) {
  Rng rng(1);
  int counts[8] = {0};
  for (int i = 0; i < 7000; ++i) {
    const SampleAugment a = DrawAugment(&rng);
    ASSERT_GE(a.pattern, 1);
    ASSERT_LE(a.pattern, 7);
    ++counts[a.pattern];
  }
  // Uniform: each pattern 1000 +- 5 sigma (sigma = sqrt(7000 * 1/7 * 6/7) ~ 29).
  for (int p = 1; p <= 7; ++p) EXPECT_NEAR(counts[p], 1000, 150) << "pattern " << p;
}

TEST(BatchTest, MaskedChannelsAreZeroAndFlagged) {
  const VoxelSample s = testing::MakeScene(3).sample;
  std::vector<VoxelSample> samples(7, s);
  std::vector<SampleAugment> augment;
  for (int p = 1; p <= 7; ++p) augment.push_back({p, false});
  const Batch b = MakeBatch(samples, augment);
  for (int p = 1; p <= 7; ++p) {
    for (int c = 0; c < 3; ++c) {
      const bool masked = (p >> c) & 1;
      const torch::Tensor o = b.input[p - 1][c], m = b.input[p - 1][3 + c];
      EXPECT_EQ(b.mask[p - 1][c].item<float>(), masked ? 1.0f : 0.0f);
      if (masked) {
        EXPECT_EQ(o.abs().sum().item<float>(), 0.0f) << "pattern " << p << " channel " << c;
        EXPECT_EQ(m.min().item<float>(), 1.0f);
      } else {
        EXPECT_TRUE(torch::equal(o, b.target[p - 1][c]));
        EXPECT_EQ(m.abs().sum().item<float>(), 0.0f);
      }
      // The target always holds the truth.
      EXPECT_GT(b.target[p - 1][c].sum().item<float>(), 0.0f);
    }
  }
}

TEST(BatchTest, FlipMirrorsInputAndTargetInY) {
  const VoxelSample s = testing::MakeScene(4).sample;
  const Batch plain = MakeBatch({s}, {{1, false}});
  const Batch flipped = MakeBatch({s}, {{1, true}});
  EXPECT_TRUE(torch::equal(FlipY(plain.input), flipped.input));
  EXPECT_TRUE(torch::equal(FlipY(plain.target), flipped.target));
  const int v = VoxelIndex(5, 3, 7), w = VoxelIndex(5, MirrorY(3), 7);
  EXPECT_EQ(flipped.target[0][2].flatten()[w].item<float>(), s.blade[v] ? 1.0f : 0.0f);
}

TEST(BatchTest, RejectsWrongSizedChannel) {
  VoxelSample s = testing::MakeScene(5).sample;
  s.object.resize(10);
  s.episode = 42;
  try {
    MakeBatch({s}, {{4, false}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "MakeBatch: episode 42 channel 1 holds 10 bytes, must hold 32^3");
  }
}

}  // namespace
}  // namespace stowsim::model
