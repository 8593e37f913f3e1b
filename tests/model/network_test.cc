// The VulcanVoxel network: shapes, and the two execution paths agreeing.
#include "model/vulcan_voxel.h"

#include <gtest/gtest.h>

namespace stowsim::model {
namespace {

TEST(VulcanVoxelTest, OutputShapeIsThreeLogitChannels) {
  VulcanVoxel net(1);
  torch::NoGradGuard no_grad;
  const torch::Tensor y = net->forward(torch::rand({2, 6, 32, 32, 32}));
  EXPECT_EQ(y.sizes(), (std::vector<int64_t>{2, 3, 32, 32, 32}));
}

TEST(VulcanVoxelTest, FastPathMatchesReferencePath) {
  VulcanVoxel net(2);
  torch::NoGradGuard no_grad;
  const torch::Tensor x = (torch::rand({1, 6, 32, 32, 32}) > 0.7).to(torch::kFloat32);
  const torch::Tensor fast = net->forward(x, ConvPath::kOneDnn);
  const torch::Tensor ref = net->forward(x, ConvPath::kReference);
  const double scale = ref.abs().max().item<double>();
  EXPECT_GT(scale, 0);
  EXPECT_LT((fast - ref).abs().max().item<double>(), 1e-4 * scale);
}

TEST(VulcanVoxelTest, FastPathGradientsMatchReference) {
  VulcanVoxel net(3);
  const torch::Tensor x = (torch::rand({2, 6, 32, 32, 32}) > 0.7).to(torch::kFloat32);
  std::vector<torch::Tensor> grads[2];
  int i = 0;
  for (ConvPath path : {ConvPath::kOneDnn, ConvPath::kReference}) {
    net->zero_grad();
    net->forward(x, path).square().mean().backward();
    for (const auto& p : net->parameters()) grads[i].push_back(p.grad().clone());
    ++i;
  }
  ASSERT_EQ(grads[0].size(), grads[1].size());
  for (size_t k = 0; k < grads[0].size(); ++k) {
    const double scale = grads[1][k].abs().max().item<double>() + 1e-12;
    EXPECT_LT((grads[0][k] - grads[1][k]).abs().max().item<double>(), 1e-3 * scale) << "parameter " << k;
  }
}

TEST(VulcanVoxelTest, SameSeedSameWeights) {
  VulcanVoxel a(5), b(5), c(6);
  const auto pa = a->parameters(), pb = b->parameters(), pc = c->parameters();
  EXPECT_TRUE(torch::equal(pa[0], pb[0]));
  EXPECT_FALSE(torch::equal(pa[0], pc[0]));
}

}  // namespace
}  // namespace stowsim::model
