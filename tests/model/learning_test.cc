// The quick learning check: a few Adam steps on two scenes lower the loss.
#include <gtest/gtest.h>

#include "tests/model/fit.h"

namespace stowsim::model {
namespace {

using testing::Fit;
using testing::Scenes;

TEST(LearningTest, LossFallsOnTwoScenes) {
  VulcanVoxel net(1);
  const std::vector<double> losses = Fit(net, Scenes(2), 40, 0);
  EXPECT_LT(losses.back(), 0.75 * losses.front());
}

}  // namespace
}  // namespace stowsim::model
