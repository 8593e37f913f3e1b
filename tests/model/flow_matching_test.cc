// Flow matching: the Euler sampler, the training pairs, the noise and the
// density score (model/flow_matching.h).
#include "model/flow_matching.h"

#include <gtest/gtest.h>

namespace stowsim::model {
namespace {

TEST(FlowMatchingTest, EulerFollowsTheRectifiedFlowToItsTargetExactly) {
  // For one data point x1 the ideal rectified-flow velocity is (x1 - x) / (1 - t):
  // every Euler step lands on the straight line, and the last one on x1.
  Rng rng(1);
  const torch::Tensor x1 = GaussianNoise({4, 10}, &rng);
  const torch::Tensor x0 = GaussianNoise({4, 10}, &rng);
  for (int steps : {1, 7, 100}) {
    const torch::Tensor x = IntegrateEuler(
        [&](const torch::Tensor& xt, const torch::Tensor& t) {
          return (x1 - xt) / (1 - t).view({-1, 1});
        },
        x0, steps);
    EXPECT_LT((x - x1).abs().max().item<double>(), 1e-5) << steps << " steps";
  }
}

TEST(FlowMatchingTest, EulerIntegratesALinearFieldAsTheRecursionSays) {
  // dx/dt = -x: Euler gives x0 (1 - 1/n)^n, not exp(-1).
  const torch::Tensor x0 = torch::ones({1, 3});
  const torch::Tensor x =
      IntegrateEuler([](const torch::Tensor& xt, const torch::Tensor&) { return -xt; }, x0, 10);
  EXPECT_NEAR(x[0][0].item<double>(), std::pow(0.9, 10), 1e-6);
  EXPECT_THROW(
      IntegrateEuler([](const torch::Tensor& xt, const torch::Tensor&) { return xt; }, x0, 0),
      std::invalid_argument);
}

TEST(FlowMatchingTest, PairsLieOnTheStraightPathWithItsVelocity) {
  Rng rng(2);
  const torch::Tensor x1 = GaussianNoise({64, 5}, &rng);
  const FlowPair p = DrawFlowPair(x1, &rng);
  ASSERT_EQ(p.t.sizes(), torch::IntArrayRef({64}));
  EXPECT_GE(p.t.min().item<double>(), 0.0);
  EXPECT_LT(p.t.max().item<double>(), 1.0);
  // x_t + (1 - t) (x1 - x0) = x1.
  const torch::Tensor back = p.xt + (1 - p.t).view({-1, 1}) * p.velocity;
  EXPECT_LT((back - x1).abs().max().item<double>(), 1e-5);
}

TEST(FlowMatchingTest, RowsOfAGlobalBatchGetTheWholeBatchsNoiseAndTimes) {
  // Data-parallel ranks each hold rows of one global batch (model/batch.h):
  // together they must draw what one process draws for the whole batch.
  const torch::Tensor x1 = torch::randn({5, 3, 2});
  Rng whole_rng(9);
  const FlowPair whole = DrawFlowPair(x1, &whole_rng);
  for (const auto& [first, n] : {std::pair<int64_t, int64_t>{0, 2}, {2, 3}, {4, 1}}) {
    Rng rng(9);
    const FlowPair part = DrawFlowPair(x1.slice(0, first, first + n), &rng, first, 5);
    EXPECT_TRUE(torch::equal(part.xt, whole.xt.slice(0, first, first + n))) << first;
    EXPECT_TRUE(torch::equal(part.t, whole.t.slice(0, first, first + n))) << first;
    EXPECT_TRUE(torch::equal(part.velocity, whole.velocity.slice(0, first, first + n))) << first;
  }
  Rng rng(9);
  EXPECT_THROW(DrawFlowPair(x1.slice(0, 0, 3), &rng, 3, 5), std::invalid_argument);
}

TEST(FlowMatchingTest, NoiseIsSeededAndStandardNormal) {
  Rng a(7), b(7), c(8);
  const torch::Tensor na = GaussianNoise({200000}, &a);
  EXPECT_TRUE(torch::equal(na, GaussianNoise({200000}, &b)));
  EXPECT_FALSE(torch::equal(na, GaussianNoise({200000}, &c)));
  EXPECT_NEAR(na.mean().item<double>(), 0.0, 0.01);
  EXPECT_NEAR(na.std().item<double>(), 1.0, 0.01);
}

TEST(FlowMatchingTest, DensityRanksTheClusterAboveTheOutlier) {
  Rng rng(3);
  torch::Tensor s = 0.05 * GaussianNoise({11, 10}, &rng);
  s[10] += 2.0;
  const std::vector<double> d = KernelDensityScores(s, 0.2);
  ASSERT_EQ(d.size(), 11u);
  for (int i = 0; i < 10; ++i) EXPECT_GT(d[i], d[10]);
}

}  // namespace
}  // namespace stowsim::model
