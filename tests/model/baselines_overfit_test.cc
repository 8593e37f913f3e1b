// Learning checks of the four flow-matching baselines (docs/baselines.md):
//  - each overfits 8 synthetic scenes: its top-1 placement lies within 1 cm
//    (root and tip) and 10° of the scene's production pose;
//  - the voxel methods, given a y-mirrored scene, predict the mirrored pose;
//  - each pose method learns a known two-mode target (one observation, two
//    equally likely poses): its samples split between both modes; Voxel FM
//    Voxel's samples split between the two poses' blades.
// Minutes on 2 cores, so labelled slow (CI skips it; docs/baselines.md runs it).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "model/heap.h"
#include "model/method.h"
#include "model/pose_codec.h"
#include "perception/voxelize.h"
#include "tests/model/synthetic.h"

namespace stowsim::model {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Adam from lr 2e-3 with a cosine decay to 0 over `steps` on `samples`
/// (blade masked, random flips, each sample `repeat` times per step); returns
/// the last loss.
double Fit(MethodModel* m, const std::vector<VoxelSample>& samples, int steps, int repeat) {
  torch::set_num_threads(2);
  KeepTensorMemoryInHeap();
  torch::optim::Adam adam(m->weights().parameters(), torch::optim::AdamOptions(2e-3));
  Rng rng(3), noise(4);
  double last = 0;
  std::vector<VoxelSample> batch;
  for (int r = 0; r < repeat; ++r) batch.insert(batch.end(), samples.begin(), samples.end());
  for (int step = 0; step < steps; ++step) {
    std::vector<SampleAugment> augment;
    for (size_t i = 0; i < batch.size(); ++i) augment.push_back({kBladeOnly, rng.Bernoulli(0.5)});
    for (auto& group : adam.param_groups()) {
      static_cast<torch::optim::AdamOptions&>(group.options())
          .lr(2e-3 * 0.5 * (1 + std::cos(kPi * step / steps)));
    }
    adam.zero_grad();
    const torch::Tensor loss = m->Loss(MakeBatch(batch, augment), &noise, ConvPath::kReference);
    loss.backward();
    adam.step();
    last = loss.item<double>();
  }
  return last;
}

/// The scene mirrored in y (voxels and the production pose).
VoxelSample Mirrored(const VoxelSample& s) {
  VoxelSample m = s;
  m.occupy = testing::MirrorGrid(s.occupy);
  m.object = testing::MirrorGrid(s.object);
  m.blade = testing::MirrorGrid(s.blade);
  m.production = MirrorPlacementY(s.production);
  return m;
}

BladePlacement TopOne(MethodModel* m, const VoxelSample& s) {
  torch::NoGradGuard no_grad;
  InferenceOptions o;
  o.seed = 11;
  const ExtractedPoses p = m->Predict(MakeBatch({s}, {{kBladeOnly, false}}), BladeSpec{}, o);
  EXPECT_FALSE(p.top_k.empty());
  return p.top_k.empty() ? BladePlacement{} : p.top_k[0].placement;
}

std::vector<VoxelSample> Scenes() {
  std::vector<VoxelSample> out;
  for (int i = 0; i < 8; ++i) out.push_back(testing::MakeSceneWithViews(200 + i).sample);
  return out;
}

class BaselineOverfitSlowTest : public ::testing::TestWithParam<MethodId> {
 protected:
  MethodModel* Trained() {
    static std::map<MethodId, std::unique_ptr<MethodModel>> trained;
    auto& m = trained[GetParam()];
    if (!m) {
      m = MakeMethodModel(GetParam(), 1);
      const bool voxel_flow = GetParam() == MethodId::kVoxelFmVoxel;
      // Voxel FM Voxel: 5,000 steps of all 8 scenes; with focal + Dice 2,500 left
      // two scenes 1.1-1.3 cm off (docs/baselines.md "Follow-ups").
      const double loss = Fit(m.get(), Scenes(), voxel_flow ? 5000 : 3000, voxel_flow ? 1 : 2);
      std::printf("%s: last training loss %.4f\n", m->info().cli, loss);
    }
    return m.get();
  }
};

TEST_P(BaselineOverfitSlowTest, TopOneIsTheProductionPose) {
  MethodModel* m = Trained();
  for (const VoxelSample& s : Scenes()) {
    const BladePlacement p = TopOne(m, s);
    EXPECT_LT(testing::Distance(p, s.production), 0.01) << m->info().cli << " scene " << s.episode;
    EXPECT_LT(testing::AngleDeg(p, s.production), 10.0) << m->info().cli << " scene " << s.episode;
  }
}

TEST_P(BaselineOverfitSlowTest, MirroredSceneGivesMirroredPose) {
  if (!Info(GetParam()).voxels) GTEST_SKIP() << "the y-flip check is for the voxel methods";
  MethodModel* m = Trained();
  for (const VoxelSample& s : Scenes()) {
    const BladePlacement plain = TopOne(m, s);
    const BladePlacement back = MirrorPlacementY(TopOne(m, Mirrored(s)));
    EXPECT_LT(testing::Distance(plain, back), 0.01) << m->info().cli << " scene " << s.episode;
    EXPECT_LT(testing::AngleDeg(plain, back), 10.0) << m->info().cli << " scene " << s.episode;
  }
}

TEST_P(BaselineOverfitSlowTest, LearnsATwoModeTarget) {
  if (!Info(GetParam()).pose_target) GTEST_SKIP() << "a pose distribution test";
  // One observation, two production poses 8 cm apart, equally often.
  const VoxelSample a = testing::MakeSceneWithViews(400).sample;
  VoxelSample b = a;
  b.production.X_BP.translation().y() += a.production.X_BP.translation().y() > 0 ? -0.08 : 0.08;
  const auto m = MakeMethodModel(GetParam(), 2);
  // 7,500 steps: at 1,500 and 4,500 the samples were still spread (Voxel FM
  // Pose: 98 and 170 of 200 within 2 cm; docs/baselines.md "Checks").
  const double loss = Fit(m.get(), {a, b}, 7500, 8);
  std::printf("%s two-mode: last training loss %.4f\n", Info(GetParam()).cli, loss);
  torch::NoGradGuard no_grad;
  InferenceOptions o;
  o.samples = 200;
  o.candidates = 200;
  o.seed = 5;
  const ExtractedPoses p = m->Predict(MakeBatch({a}, {{kBladeOnly, false}}), BladeSpec{}, o);
  ASSERT_EQ(p.candidates.size(), 200u);
  // The counts, and how sharp the samples are whatever the counts:
  // percentiles of each sample's root and tip distance and angle to its
  // nearer mode.
  int near_a = 0, near_b = 0;
  std::vector<double> root, tip, angle;
  for (const ScoredPlacement& c : p.candidates) {
    const double to_a = testing::Distance(c.placement, a.production);
    const double to_b = testing::Distance(c.placement, b.production);
    near_a += to_a < 0.02;
    near_b += to_b < 0.02;
    const BladePlacement& mode = to_a < to_b ? a.production : b.production;
    root.push_back((c.placement.X_BP.translation() - mode.X_BP.translation()).norm());
    tip.push_back((c.placement.TipInB() - mode.TipInB()).norm());
    angle.push_back(testing::AngleDeg(c.placement, mode));
  }
  for (auto* v : {&root, &tip, &angle}) std::sort(v->begin(), v->end());
  std::printf(
      "%s two-mode samples to the nearer mode: root p50 %.2f p90 %.2f cm, tip p50 %.2f "
      "p90 %.2f cm, angle p50 %.1f p90 %.1f deg\n",
      Info(GetParam()).cli, 100 * root[100], 100 * root[180], 100 * tip[100], 100 * tip[180],
      angle[100], angle[180]);
  EXPECT_GE(near_a + near_b, 180) << Info(GetParam()).cli;
  EXPECT_GE(near_a, 60) << Info(GetParam()).cli;
  EXPECT_GE(near_b, 60) << Info(GetParam()).cli;
}

// Voxel FM Voxel's samples are occupancy grids, so its two-mode target is two
// blades: one observation whose free space holds both plates (8 cm apart in y),
// each the O_blade target of half the training samples. BladeProbability is
// the fraction of flow samples holding each voxel, so over the voxels of one
// plate only (not the other's) it measures how many samples chose that mode.
TEST(VoxelFmVoxelTwoModeSlowTest, SamplesSplitBetweenTheTwoBlades) {
  VoxelSample a = testing::MakeSceneWithViews(400).sample;
  VoxelSample b = a;
  b.production.X_BP.translation().y() += a.production.X_BP.translation().y() > 0 ? -0.08 : 0.08;
  b.blade = perception::VoxelizeBlade(BladeSpec{}, b.production);
  for (int v = 0; v < kVoxelCount; ++v) {
    if (!b.blade[v]) continue;  // the observation leaves both plates free
    a.occupy[v] = a.object[v] = 0;
  }
  b.occupy = a.occupy;
  b.object = a.object;
  std::vector<int> only_a, only_b, neither;
  for (int v = 0; v < kVoxelCount; ++v) {
    if (a.blade[v] && !b.blade[v]) only_a.push_back(v);
    if (b.blade[v] && !a.blade[v]) only_b.push_back(v);
    if (!a.blade[v] && !b.blade[v]) neither.push_back(v);
  }
  ASSERT_GE(only_a.size(), 50u);
  ASSERT_GE(only_b.size(), 50u);

  const auto m = MakeMethodModel(MethodId::kVoxelFmVoxel, 2);
  const double loss = Fit(m.get(), {a, b}, 7500, 2);
  torch::NoGradGuard no_grad;
  InferenceOptions o;
  o.samples = 256;
  o.seed = 5;
  const std::vector<float> held = m->BladeProbability(MakeBatch({a}, {{kBladeOnly, false}}), o);
  const auto mean_over = [&held](const std::vector<int>& voxels) {
    double sum = 0;
    for (int v : voxels) sum += held[v];
    return sum / static_cast<double>(voxels.size());
  };
  const double share_a = mean_over(only_a), share_b = mean_over(only_b);
  const double elsewhere = mean_over(neither);
  std::printf(
      "voxel-fm-voxel two-mode: last training loss %.4f; of 256 samples, plate a held by %.2f, "
      "plate b by %.2f; other voxels %.4f\n",
      loss, share_a, share_b, elsewhere);
  // Both modes are drawn about equally often: the pose methods' bar, at least
  // 30 % at each (256 fair draws put fewer than 77 on one side with
  // probability below 1e-10) ...
  EXPECT_GE(share_a, 0.3);
  EXPECT_GE(share_b, 0.3);
  // ... each sample holds one whole plate: neither blends (a sum well below 1)
  // nor holds both (a sum well above 1) ...
  EXPECT_NEAR(share_a + share_b, 1.0, 0.2);
  // ... and nothing else.
  EXPECT_LT(elsewhere, 0.01);
}

INSTANTIATE_TEST_SUITE_P(Methods, BaselineOverfitSlowTest,
                         ::testing::Values(MethodId::kRgbFm, MethodId::kPcFm,
                                           MethodId::kVoxelFmPose, MethodId::kVoxelFmVoxel),
                         [](const ::testing::TestParamInfo<MethodId>& param) {
                           std::string name = Info(param.param).cli;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

}  // namespace
}  // namespace stowsim::model
