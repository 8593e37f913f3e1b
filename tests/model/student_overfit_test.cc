// VV Distill learning (model/student.h): the student overfits 8 synthetic
// scenes to its teacher's occupancy (Dice >= 0.9), and, trained on flips,
// gives the mirrored prediction for the mirrored view (the crop flipped and
// the camera mirrored) within one voxel. Minutes on 2 cores, so labelled slow.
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

/// Dice of the thresholded student against the thresholded teacher.
double TeacherDice(StudentNet& net, const Batch& b) {
  torch::NoGradGuard no_grad;
  const torch::Tensor pred = (net(b.rgb, b.lift, b.lift_features) > 0).to(torch::kFloat32);
  const torch::Tensor target = (b.teacher > 0.5).to(torch::kFloat32);
  return 2 * (pred * target).sum().item<double>() /
         (pred.sum().item<double>() + target.sum().item<double>());
}

class StudentLearningSlowTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    torch::set_num_threads(2);
    KeepTensorMemoryInHeap();
    samples_ = new std::vector<VoxelSample>(StudentScenes(8, 200));
    net_ = new StudentNet();
    torch::optim::Adam adam((*net_)->parameters(), torch::optim::AdamOptions(2e-3));
    Rng rng(4);
    const Batch plain = Plain(*samples_);
    for (int step = 0; step < 3000; ++step) {
      std::vector<SampleAugment> augment;
      for (size_t i = 0; i < samples_->size(); ++i)
        augment.push_back({kBladeOnly, rng.Bernoulli(0.5)});
      const Batch b = MakeBatch(*samples_, augment);
      adam.zero_grad();
      const torch::Tensor loss = DistillLoss((*net_)(b.rgb, b.lift, b.lift_features), b.teacher,
                                             b.target.select(1, 2).unsqueeze(1));
      loss.backward();
      adam.step();
      steps_ = step + 1;
      if (step % 25 == 24 && TeacherDice(*net_, plain) > 0.95 &&
          TeacherDice(*net_, Plain(*samples_, true)) > 0.95) {
        break;
      }
    }
    dice_ = TeacherDice(*net_, plain);
  }
  static void TearDownTestSuite() {
    delete samples_;
    delete net_;
  }
  static std::vector<VoxelSample>* samples_;
  static StudentNet* net_;
  static double dice_;
  static int steps_;
};
std::vector<VoxelSample>* StudentLearningSlowTest::samples_ = nullptr;
StudentNet* StudentLearningSlowTest::net_ = nullptr;
double StudentLearningSlowTest::dice_ = 0;
int StudentLearningSlowTest::steps_ = 0;

TEST_F(StudentLearningSlowTest, OverfitsEightScenesToTheTeacher) {
  EXPECT_GE(dice_, 0.9) << "after " << steps_ << " steps";
}

TEST_F(StudentLearningSlowTest, MirroredViewGivesTheMirroredPredictionWithinOneVoxel) {
  torch::NoGradGuard no_grad;
  StudentNet& net = *net_;
  const Batch plain = Plain(*samples_), flipped = Plain(*samples_, true);
  const torch::Tensor a = net(plain.rgb, plain.lift, plain.lift_features) > 0;
  const torch::Tensor b = FlipY(net(flipped.rgb, flipped.lift, flipped.lift_features)) > 0;
  // Each occupied voxel of one has an occupied voxel of the other within one
  // voxel (3³ neighbourhood), both ways.
  auto near = [](const torch::Tensor& x) {
    return torch::max_pool3d(x.to(torch::kFloat32), {3, 3, 3}, {1, 1, 1}, {1, 1, 1}) > 0;
  };
  const double a_count = a.sum().item<double>(), b_count = b.sum().item<double>();
  ASSERT_GT(a_count, 0);
  ASSERT_GT(b_count, 0);
  const double a_in_b = (a & near(b)).sum().item<double>() / a_count;
  const double b_in_a = (b & near(a)).sum().item<double>() / b_count;
  EXPECT_GE(a_in_b, 0.99);
  EXPECT_GE(b_in_a, 0.99);
  // And the top placement: the same root within one voxel.
  for (int i = 0; i < static_cast<int>(samples_->size()); ++i) {
    std::vector<float> pa(kVoxelCount), pb(kVoxelCount);
    const torch::Tensor sa =
        torch::sigmoid(net(plain.rgb.slice(0, i, i + 1), plain.lift.slice(0, i, i + 1),
                           plain.lift_features.slice(0, i, i + 1)))
            .contiguous();
    const torch::Tensor sb =
        torch::sigmoid(FlipY(net(flipped.rgb.slice(0, i, i + 1), flipped.lift.slice(0, i, i + 1),
                                 flipped.lift_features.slice(0, i, i + 1))))
            .contiguous();
    std::copy(sa.data_ptr<float>(), sa.data_ptr<float>() + kVoxelCount, pa.begin());
    std::copy(sb.data_ptr<float>(), sb.data_ptr<float>() + kVoxelCount, pb.begin());
    const ExtractedPoses x = ExtractPoses(pa, BladeSpec{}), y = ExtractPoses(pb, BladeSpec{});
    ASSERT_FALSE(x.top_k.empty());
    ASSERT_FALSE(y.top_k.empty());
    EXPECT_LT(
        (x.top_k[0].placement.X_BP.translation() - y.top_k[0].placement.X_BP.translation()).norm(),
        kVoxelSize)
        << "scene " << i;
  }
}

}  // namespace
}  // namespace stowsim::model
