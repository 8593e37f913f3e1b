// VV Distill (model/student.h): shapes, the two paths, the loss's λ.
// student_overfit_test.cc (slow) has the learning.
#include "model/student.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/rng.h"
#include "core/voxel_grid.h"
#include "model/batch.h"
#include "model/heap.h"
#include "model/lifting.h"
#include "model/loss.h"
#include "model/method.h"
#include "model/pose_extraction.h"
#include "tests/model/synthetic.h"

namespace stowsim::model {
namespace {

using testing::StudentScenes;

Batch Plain(const std::vector<VoxelSample>& samples, bool flip = false) {
  return MakeBatch(samples, std::vector<SampleAugment>(samples.size(), {kBladeOnly, flip}));
}

TEST(StudentTest, MapsTheCropAndItsLiftingToOneLogitPerVoxel) {
  torch::NoGradGuard no_grad;
  StudentNet net;
  const Batch b = Plain(StudentScenes(2, 40));
  ASSERT_TRUE(b.lift.defined());
  EXPECT_EQ(b.lift.sizes(), torch::IntArrayRef({2, kLiftCells}));
  EXPECT_EQ(b.lift_features.sizes(),
            torch::IntArrayRef({2, kLiftFeatures, kLiftGrid, kLiftGrid, kLiftGrid}));
  const torch::Tensor logits = net(b.rgb, b.lift, b.lift_features);
  EXPECT_EQ(logits.sizes(), torch::IntArrayRef({2, 1, kVoxels, kVoxels, kVoxels}));
  // The oneDNN path (the predictor's) gives the same numbers.
  const torch::Tensor fast = net(b.rgb, b.lift, b.lift_features, ConvPath::kOneDnn);
  EXPECT_LT((logits - fast).abs().max().item<double>(),
            1e-4 * (1 + logits.abs().max().item<double>()));
}

TEST(StudentTest, LambdaWeighsTheTeacherAgainstTheTruth) {
  torch::manual_seed(3);
  const torch::Tensor logits = torch::randn({2, 1, kVoxels, kVoxels, kVoxels});
  const torch::Tensor teacher = torch::rand({2, 1, kVoxels, kVoxels, kVoxels});
  const torch::Tensor truth =
      (torch::rand({2, 1, kVoxels, kVoxels, kVoxels}) > 0.9).toType(torch::kFloat32);
  const torch::Tensor all = torch::ones({2, 1});
  const double teacher_only = MaskedLoss(logits, teacher, all).item<double>();
  const double truth_only = MaskedLoss(logits, truth, all).item<double>();
  EXPECT_NEAR(DistillLoss(logits, teacher, truth, 1.0).item<double>(), teacher_only, 1e-6);
  EXPECT_NEAR(DistillLoss(logits, teacher, truth, 0.0).item<double>(), truth_only, 1e-6);
  EXPECT_NEAR(DistillLoss(logits, teacher, truth).item<double>(),
              0.7 * teacher_only + 0.3 * truth_only, 1e-6);
  EXPECT_GT(std::abs(teacher_only - truth_only), 1e-3);  // the two terms differ here
}

TEST(StudentTest, TrainingNeedsTheTeacher) {
  std::vector<VoxelSample> samples = StudentScenes(1, 50);
  samples[0].teacher.clear();
  const auto m = MakeMethodModel(MethodId::kVvDistill, 1);
  Rng rng(1);
  EXPECT_THROW(m->Loss(Plain(samples), &rng, ConvPath::kReference), std::invalid_argument);
}

}  // namespace
}  // namespace stowsim::model
