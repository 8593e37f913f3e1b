// Learning: the network overfits 8 synthetic scenes to blade Dice > 0.9, and
// the trained model, given a y-mirrored scene, predicts the mirrored pose.
// Minutes on 2 cores, so labelled slow; learning_test.cc is the quick variant
// that runs with the unit tests.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "model/batch.h"
#include "model/checkpoint.h"
#include "model/loss.h"
#include "model/pose_extraction.h"
#include "model/predictor.h"
#include "model/vulcan_voxel.h"
#include "tests/model/fit.h"
#include "tests/model/synthetic.h"

namespace stowsim::model {
namespace {

class OverfitSlowTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    samples_ = new std::vector<VoxelSample>(testing::Scenes(8));
    VulcanVoxel net(2);
    testing::Fit(net, *samples_, 4000, 0.98);
    dice_ = testing::BladeDice(net, *samples_);
    path_ = (std::filesystem::temp_directory_path() / "stowsim_overfit_test.vvckpt").string();
    SaveCheckpoint(path_, net, nullptr, {});
  }
  static void TearDownTestSuite() { delete samples_; }
  static std::vector<VoxelSample>* samples_;
  static double dice_;
  static std::string path_;
};
std::vector<VoxelSample>* OverfitSlowTest::samples_ = nullptr;
double OverfitSlowTest::dice_ = 0;
std::string OverfitSlowTest::path_;

TEST_F(OverfitSlowTest, ReachesBladeDiceAboveNinetyPercent) { EXPECT_GT(dice_, 0.9); }

TEST_F(OverfitSlowTest, MirroredSceneGivesMirroredPose) {
  Predictor predictor(path_);
  int checked = 0;
  for (const VoxelSample& s : *samples_) {
    const ExtractedPoses plain =
        ExtractPoses(predictor.PredictBlade(s.occupy, s.object), BladeSpec{});
    // Predict on the mirrored scene, undo the flip on Ô, extract.
    const std::vector<float> mirrored = testing::MirrorGrid(
        predictor.PredictBlade(testing::MirrorGrid(s.occupy), testing::MirrorGrid(s.object)));
    const ExtractedPoses back = ExtractPoses(mirrored, BladeSpec{});
    ASSERT_FALSE(plain.top_k.empty());
    ASSERT_FALSE(back.top_k.empty());
    const Eigen::Vector3d d =
        plain.top_k[0].placement.X_BP.translation() - back.top_k[0].placement.X_BP.translation();
    EXPECT_LT(d.norm(), kVoxelSize) << "episode " << s.episode;
    EXPECT_LE(std::abs(plain.top_k[0].placement.extension - back.top_k[0].placement.extension),
              kVoxelSize + 1e-9)
        << "episode " << s.episode << ": extensions " << plain.top_k[0].placement.extension
        << " and " << back.top_k[0].placement.extension;
    // Roll within one 20° step, modulo the plate's 180° symmetry.
    const double kPi = 3.14159265358979323846;
    double d_roll = std::fmod(std::abs(plain.top_k[0].roll - back.top_k[0].roll), kPi);
    d_roll = std::min(d_roll, kPi - d_roll);
    EXPECT_LE(d_roll, 20 * kPi / 180 + 1e-9) << "episode " << s.episode;
    ++checked;
  }
  EXPECT_EQ(checked, 8);
}

}  // namespace
}  // namespace stowsim::model
