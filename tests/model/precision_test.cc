// bf16 training steps (model/precision.h): the autocast scope turns
// convolutions to bfloat16 and restores the state after it, and on one batch
// every method's bf16 loss and gradient agree with float32's within the stated
// tolerances.
#include "model/precision.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "model/batch.h"
#include "model/method.h"
#include "tests/model/synthetic.h"

namespace stowsim::model {
namespace {

TEST(PrecisionTest, NamesAreParsed) {
  EXPECT_EQ(ParsePrecision("fp32"), Precision::kFloat32);
  EXPECT_EQ(ParsePrecision("bf16"), Precision::kBFloat16);
  EXPECT_FALSE(ParsePrecision("fp16").has_value());
  EXPECT_STREQ(PrecisionName(Precision::kBFloat16), "bf16");
}

TEST(PrecisionTest, TheScopeRunsConvolutionsInBf16AndRestoresFloat32) {
  const torch::Tensor x = torch::rand({1, 2, 4, 4, 4});
  const torch::Tensor w = torch::rand({3, 2, 3, 3, 3});
  {
    const AutocastScope fp32(Precision::kFloat32, torch::kCPU);
    EXPECT_EQ(at::conv3d(x, w).scalar_type(), torch::kFloat32);
  }
  {
    const AutocastScope bf16(Precision::kBFloat16, torch::kCPU);
    EXPECT_EQ(at::conv3d(x, w).scalar_type(), torch::kBFloat16);
    {
      const AutocastScope nested(Precision::kBFloat16, torch::kCPU);
      EXPECT_EQ(at::conv3d(x, w).scalar_type(), torch::kBFloat16);
    }
    EXPECT_EQ(at::conv3d(x, w).scalar_type(), torch::kBFloat16);  // the outer scope still holds
    // Element-wise operations keep their inputs' precision.
    EXPECT_EQ(torch::relu(x).scalar_type(), torch::kFloat32);
  }
  EXPECT_EQ(at::conv3d(x, w).scalar_type(), torch::kFloat32);
}

struct StepResult {
  double loss = 0;
  torch::Tensor grad;  // every parameter's gradient, flattened and concatenated
};

/// One training step's loss and gradient of a fresh model of `id` (weights
/// seed 1) on `b`, the flow noise from Rng(5), in `precision`.
StepResult Step(MethodId id, const Batch& b, Precision precision) {
  const auto m = MakeMethodModel(id, 1);
  Rng rng(5);
  const torch::Tensor loss =
      TrainingLoss(*m, b, &rng, precision, ConvPath::kReference, torch::kCPU);
  loss.backward();
  std::vector<torch::Tensor> grads;
  for (const torch::Tensor& p : m->weights().parameters()) grads.push_back(p.grad().flatten());
  return {loss.item<double>(), torch::cat(grads).to(torch::kFloat64)};
}

// The stated tolerance (docs/model.md "Precision"): on one batch of 4
// synthetic scenes, the bf16 loss is within 1 % of float32's and the whole
// gradient points the same way (cosine similarity >= 0.995, norm within 3 %;
// measured: loss within 0.5 %, cosine >= 0.999, norm within 0.5 %). bfloat16 keeps 8 significant
// bits (relative rounding 2^-9), so the loss of a deep network differs in its third digit; a step
// computed in the wrong place (a loss in bfloat16, a layer left out of the backward pass) breaks
// these bounds.
TEST(PrecisionTest, EveryMethodsBf16StepAgreesWithFloat32OnOneBatch) {
  torch::set_num_threads(2);
  const std::vector<VoxelSample> samples = testing::StudentScenes(4, 300);
  std::vector<SampleAugment> augment;
  Rng draw(3);
  for (size_t i = 0; i < samples.size(); ++i) augment.push_back(DrawAugment(&draw));
  const Batch b = MakeBatch(samples, augment);
  for (const MethodInfo& info : Methods()) {
    const StepResult fp32 = Step(info.id, b, Precision::kFloat32);
    const StepResult bf16 = Step(info.id, b, Precision::kBFloat16);
    ASSERT_TRUE(std::isfinite(bf16.loss)) << info.cli;
    EXPECT_NE(bf16.loss, fp32.loss) << info.cli << ": bf16 changed nothing";
    EXPECT_LT(std::abs(bf16.loss - fp32.loss), 0.01 * std::abs(fp32.loss)) << info.cli;
    const double n32 = fp32.grad.norm().item<double>(), n16 = bf16.grad.norm().item<double>();
    const double cosine = (fp32.grad * bf16.grad).sum().item<double>() / (n32 * n16);
    EXPECT_GE(cosine, 0.995) << info.cli;
    EXPECT_LT(std::abs(n16 - n32), 0.03 * n32) << info.cli;
    std::printf("%-20s loss %.6f / %.6f (%.2e relative), gradient cosine %.5f, norm %.4g / %.4g\n",
                info.cli, fp32.loss, bf16.loss, std::abs(bf16.loss - fp32.loss) / fp32.loss, cosine,
                n32, n16);
  }
}

}  // namespace
}  // namespace stowsim::model
