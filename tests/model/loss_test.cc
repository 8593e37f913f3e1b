// The loss: hand-computed focal and Dice values, and masked channels only.
#include "model/loss.h"

#include <cmath>

#include <gtest/gtest.h>

namespace stowsim::model {
namespace {

// Two voxels: logit 0 (p = 0.5) with target 1, logit ln 3 (p = 0.75) with target 0.
torch::Tensor TinyLogits() { return torch::tensor({0.0f, std::log(3.0f)}).view({1, 1, 2}); }
torch::Tensor TinyTarget() { return torch::tensor({1.0f, 0.0f}).view({1, 1, 2}); }

TEST(LossTest, FocalMatchesHandComputedValues) {
  const torch::Tensor f = FocalLossMap(TinyLogits(), TinyTarget()).flatten();
  // 0.85 * (1 - 0.5)^2 * -ln 0.5 and 0.15 * (1 - 0.25)^2 * -ln 0.25.
  EXPECT_NEAR(f[0].item<double>(), 0.85 * 0.25 * std::log(2.0), 1e-6);
  EXPECT_NEAR(f[1].item<double>(), 0.15 * 0.5625 * std::log(4.0), 1e-6);
}

TEST(LossTest, DiceMatchesHandComputedValue) {
  // 1 - (2 * 0.5 + 1) / (1.25 + 1 + 1).
  const torch::Tensor d = DiceLoss(TinyLogits(), TinyTarget());
  EXPECT_EQ(d.sizes(), (std::vector<int64_t>{1, 1}));
  EXPECT_NEAR(d.item<double>(), 1 - 2.0 / 3.25, 1e-6);
}

TEST(LossTest, CombinesFocalAndThreeDiceOverMaskedChannels) {
  torch::manual_seed(1);  // the test's own data only
  const torch::Tensor logits = torch::randn({2, 3, 4, 4, 4});
  const torch::Tensor target = (torch::rand({2, 3, 4, 4, 4}) > 0.8).to(torch::kFloat32);
  const torch::Tensor mask = torch::tensor({1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 1.0f}).view({2, 3});
  const double got = MaskedLoss(logits, target, mask).item<double>();
  // Masked pairs: (0, 0), (1, 1), (1, 2).
  double focal = 0, dice = 0;
  for (auto [n, c] : {std::pair{0, 0}, {1, 1}, {1, 2}}) {
    focal += FocalLossMap(logits[n][c], target[n][c]).sum().item<double>();
    dice += DiceLoss(logits[n][c].view({1, 1, -1}), target[n][c].view({1, 1, -1})).item<double>();
  }
  EXPECT_NEAR(got, focal / (3 * 64) + 3.0 * dice / 3, 1e-5);
}

TEST(LossTest, UnmaskedLogitsGetExactlyZeroGradient) {
  torch::manual_seed(2);
  const torch::Tensor logits = torch::randn({2, 3, 4, 4, 4}).requires_grad_(true);
  const torch::Tensor target = (torch::rand({2, 3, 4, 4, 4}) > 0.5).to(torch::kFloat32);
  const torch::Tensor mask = torch::tensor({0.0f, 0.0f, 1.0f, 1.0f, 0.0f, 1.0f}).view({2, 3});
  MaskedLoss(logits, target, mask).backward();
  const torch::Tensor g = logits.grad();
  for (int n = 0; n < 2; ++n) {
    for (int c = 0; c < 3; ++c) {
      const double sum = g[n][c].abs().sum().item<double>();
      if (mask[n][c].item<float>() > 0) {
        EXPECT_GT(sum, 0) << n << "," << c;
      } else {
        EXPECT_EQ(sum, 0.0) << n << "," << c;
      }
    }
  }
}

}  // namespace
}  // namespace stowsim::model
