// Occupancy -> pose: the plate footprint against perception's VoxelizeBlade,
// components, and recovering a known placement from its own O_blade.
#include "model/pose_extraction.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/rng.h"
#include "perception/voxelize.h"
#include "tests/model/synthetic.h"

namespace stowsim::model {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<float> AsOccupancy(const std::vector<uint8_t>& grid) {
  return std::vector<float>(grid.begin(), grid.end());
}

TEST(PoseExtractionTest, FootprintMatchesVoxelizeBlade) {
  Rng rng(7);
  for (int i = 0; i < 50; ++i) {
    const BladePlacement p =
        StraightPlacement(kRootX, rng.Uniform(-0.12, 0.12), rng.Uniform(0.03, 0.27),
                          rng.Uniform(0, 2 * kPi), rng.Uniform(0.0, 0.3));
    const std::vector<uint8_t> truth = perception::VoxelizeBlade(BladeSpec{}, p);
    std::vector<uint8_t> ours(kVoxelCount, 0);
    for (int v : StraightPlateFootprint(BladeSpec{}, p)) ours[v] = 1;
    int differ = 0;
    for (int v = 0; v < kVoxelCount; ++v) differ += ours[v] != truth[v];
    EXPECT_EQ(differ, 0) << "placement " << i;
  }
}

TEST(PoseExtractionTest, LabelsTwentySixConnectedComponents) {
  std::vector<float> o(kVoxelCount, 0);
  o[VoxelIndex(1, 1, 1)] = o[VoxelIndex(2, 2, 2)] = 1;  // corner neighbours: one component
  o[VoxelIndex(10, 10, 10)] = 1;                        // a second one
  std::vector<int> labels;
  EXPECT_EQ(LabelComponents(o, 0.5, &labels), 2);
  EXPECT_EQ(labels[VoxelIndex(1, 1, 1)], labels[VoxelIndex(2, 2, 2)]);
  EXPECT_NE(labels[VoxelIndex(1, 1, 1)], labels[VoxelIndex(10, 10, 10)]);
  EXPECT_EQ(labels[VoxelIndex(0, 0, 0)], -1);
}

/// Roll difference modulo the plate's 180° symmetry, in [0, 90°].
double RollError(double a, double b) {
  double d = std::fmod(std::abs(a - b), kPi);
  return std::min(d, kPi - d);
}

TEST(PoseExtractionTest, RecoversAKnownPlacementFromItsOwnOccupancy) {
  Rng rng(11);
  for (int i = 0; i < 30; ++i) {
    const BladePlacement truth =
        StraightPlacement(kRootX, rng.Uniform(-0.1, 0.1), rng.Uniform(0.06, 0.24),
                          rng.Uniform(0, 2 * kPi), rng.Uniform(0.08, 0.28));
    const ExtractedPoses poses =
        ExtractPoses(AsOccupancy(perception::VoxelizeBlade(BladeSpec{}, truth)), BladeSpec{});
    ASSERT_EQ(poses.components, 1);
    ASSERT_FALSE(poses.top_k.empty());
    const ScoredPlacement& best = poses.top_k[0];
    const Eigen::Vector3d d = best.placement.X_BP.translation() - truth.X_BP.translation();
    EXPECT_LT(d.norm(), kVoxelSize) << "placement " << i;
    const double truth_roll = std::atan2(truth.X_BP.linear()(2, 1), truth.X_BP.linear()(1, 1));
    EXPECT_LE(RollError(best.roll, truth_roll), 20 * kPi / 180 + 1e-9) << "placement " << i;
    EXPECT_LE(std::abs(best.placement.extension - truth.extension), 2 * kVoxelSize)
        << "placement " << i;
  }
}

// The Voxel FM Voxel overfit check (baselines_overfit_test) asks for the production pose
// within 1 cm and 10° through this extraction; on its 8 scenes the scene's own O_blade
// gets there (measured: 0.16-0.43 cm, 0.4-9.6°, the angle set by the 20° roll steps), so
// that check measures the generated occupancy, not the extraction.
TEST(PoseExtractionTest, TrueBladeOfTheOverfitScenesGivesTheirProductionPose) {
  for (uint64_t seed = 200; seed < 208; ++seed) {
    const testing::SyntheticScene scene = testing::MakeScene(seed);
    const ExtractedPoses poses = ExtractPoses(AsOccupancy(scene.sample.blade), BladeSpec{});
    ASSERT_FALSE(poses.top_k.empty()) << "scene " << seed;
    const BladePlacement& best = poses.top_k[0].placement;
    EXPECT_LT(testing::Distance(best, scene.placement), 0.01) << "scene " << seed;
    EXPECT_LT(testing::AngleDeg(best, scene.placement), 10.0) << "scene " << seed;
  }
}

TEST(PoseExtractionTest, AStrayTailPastTheTipDoesNotLengthenTheBlade) {
  Rng rng(13);
  for (int i = 0; i < 20; ++i) {
    const BladePlacement truth =
        StraightPlacement(kRootX, rng.Uniform(-0.1, 0.1), rng.Uniform(0.06, 0.24),
                          rng.Uniform(0, 2 * kPi), rng.Uniform(0.08, 0.2));
    std::vector<float> o = AsOccupancy(perception::VoxelizeBlade(BladeSpec{}, truth));
    const double clean = ExtractPoses(o, BladeSpec{}).top_k.at(0).placement.extension;
    // One voxel per layer continuing the deepest layer's first voxel in x,
    // for three layers: still one 26-connected component.
    int tip = -1;
    for (int v = 0; v < kVoxelCount; ++v) {
      if (o[v] > 0.5 && (tip < 0 || v / (kVoxels * kVoxels) > tip / (kVoxels * kVoxels))) tip = v;
    }
    const int tx = tip / (kVoxels * kVoxels), ty = (tip / kVoxels) % kVoxels, tz = tip % kVoxels;
    for (int dx = 1; dx <= 3 && tx + dx < kVoxels; ++dx) o[VoxelIndex(tx + dx, ty, tz)] = 0.9f;
    const ExtractedPoses tailed = ExtractPoses(o, BladeSpec{});
    ASSERT_EQ(tailed.components, 1) << "placement " << i;
    EXPECT_DOUBLE_EQ(tailed.top_k.at(0).placement.extension, clean) << "placement " << i;
  }
}

TEST(PoseExtractionTest, ReturnsTopKAndUpToOneHundredCandidatesBestFirst) {
  const testing::SyntheticScene scene = testing::MakeScene(5);
  std::vector<float> o = AsOccupancy(scene.sample.blade);
  // A second, weaker blob far from the first.
  for (int ix = 0; ix < 6; ++ix) o[VoxelIndex(ix, 2, 30)] = 0.7f;
  const ExtractedPoses poses = ExtractPoses(o, BladeSpec{});
  EXPECT_EQ(poses.components, 2);
  EXPECT_EQ(poses.top_k.size(), 5u);
  EXPECT_EQ(poses.candidates.size(), 100u);
  for (size_t i = 1; i < poses.top_k.size(); ++i)
    EXPECT_GE(poses.top_k[i - 1].score, poses.top_k[i].score);
  // The primary list (9 distinct rolls per component) leads the candidates.
  for (size_t i = 0; i + 1 < 18; ++i)
    EXPECT_GE(poses.candidates[i].score, poses.candidates[i + 1].score);
  for (const ScoredPlacement& s : poses.candidates) EXPECT_GE(s.placement.extension, 0);
}

TEST(PoseExtractionTest, EmptyPredictionGivesNoPoses) {
  const ExtractedPoses poses = ExtractPoses(std::vector<float>(kVoxelCount, 0.0f), BladeSpec{});
  EXPECT_EQ(poses.components, 0);
  EXPECT_TRUE(poses.top_k.empty());
  EXPECT_TRUE(poses.candidates.empty());
}

TEST(PoseExtractionTest, LowConfidenceLowersTheThreshold) {
  std::vector<float> o(kVoxelCount, 0.0f);
  for (int ix = 0; ix < 10; ++ix) o[VoxelIndex(ix, 16, 10)] = 0.3f;
  const ExtractedPoses poses = ExtractPoses(o, BladeSpec{});
  EXPECT_EQ(poses.components, 1);
  EXPECT_FALSE(poses.top_k.empty());
}

}  // namespace
}  // namespace stowsim::model
