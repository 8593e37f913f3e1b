// The six methods behind model/method.h: shapes, FiLM conditioning,
// checkpoints (round trip, refusal of another method), predictions and the
// trainer on each, on tiny synthetic scenes (seconds).
#include "model/method.h"

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"
#include "model/checkpoint.h"
#include "model/flow_nets.h"
#include "model/pose_codec.h"
#include "model/predictor.h"
#include "model/trainer.h"
#include "tests/model/synthetic.h"

namespace stowsim::model {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string FreshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "stowsim_method_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::vector<VoxelSample> Samples(int n, uint64_t first = 300) {
  return testing::StudentScenes(n, first);
}

Batch TrainBatch(const std::vector<VoxelSample>& samples) {
  return MakeBatch(samples, std::vector<SampleAugment>(samples.size(), {kBladeOnly, false}));
}

InferenceOptions Quick() {
  InferenceOptions o;
  o.samples = 6;
  o.steps = 3;
  o.k = 5;
  o.candidates = 20;
  return o;
}

std::vector<MethodId> AllMethods() {
  std::vector<MethodId> ids;
  for (const MethodInfo& m : Methods()) ids.push_back(m.id);
  return ids;
}

TEST(MethodTest, NamesAreUniqueAndParsed) {
  EXPECT_EQ(Methods().size(), 7u);
  for (const MethodInfo& m : Methods()) {
    EXPECT_EQ(&MethodByCli(m.cli), &Info(m.id));
    EXPECT_EQ(MethodOfDescriptor(MakeMethodModel(m.id, 0)->Descriptor()), &Info(m.id));
  }
  try {
    MethodByCli("diffusion");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(
        e.what(),
        "command line: --method = diffusion, must be one of "
        "vulcanvoxel|rgb-fm|pc-fm|voxel-fm-pose|voxel-fm-voxel|voxel-fm-voxel-bce|vv-distill");
  }
}

TEST(MethodTest, EveryMethodGivesAFiniteLossAndPlacements) {
  torch::set_num_threads(2);
  const std::vector<VoxelSample> samples = Samples(2);
  const Batch b = TrainBatch(samples);
  for (MethodId id : AllMethods()) {
    const auto m = MakeMethodModel(id, 1);
    Rng rng(5);
    const torch::Tensor loss = m->Loss(b, &rng, ConvPath::kReference);
    EXPECT_EQ(loss.dim(), 0) << m->info().cli;
    EXPECT_TRUE(std::isfinite(loss.item<double>())) << m->info().cli;
    loss.backward();
    int with_grad = 0;
    for (const torch::Tensor& p : m->weights().parameters()) with_grad += p.grad().defined();
    EXPECT_EQ(with_grad, static_cast<int>(m->weights().parameters().size())) << m->info().cli;

    torch::NoGradGuard no_grad;
    const Batch one = MakeBatch({samples[0]}, {{kBladeOnly, false}});
    const ExtractedPoses p = m->Predict(one, BladeSpec{}, Quick());
    EXPECT_EQ(p.top_k.size(), 5u) << m->info().cli;
    EXPECT_GE(p.candidates.size(), 5u) << m->info().cli;
    EXPECT_LE(p.candidates.size(), 20u) << m->info().cli;
    for (size_t i = 1; i < p.top_k.size(); ++i) EXPECT_GE(p.top_k[i - 1].score, p.top_k[i].score);
    const std::vector<float> blade = m->BladeProbability(one, Quick());
    const bool occupancy = id == MethodId::kVulcanVoxel || id == MethodId::kVoxelFmVoxel ||
                           id == MethodId::kVoxelFmVoxelBce || id == MethodId::kVvDistill;
    EXPECT_EQ(blade.size(), occupancy ? static_cast<size_t>(kVoxelCount) : 0u) << m->info().cli;
  }
}

TEST(MethodTest, VelocityNetworksHaveTheirShapesAndFilmConditionsThem) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(0);
  PoseVelocityNet pose;
  VoxelVelocityNet voxel;
  Rng rng(2);
  const torch::Tensor x = torch::randn({3, kPoseDims});
  const torch::Tensor t = torch::full({3}, 0.3f);
  const torch::Tensor c1 = torch::randn({3, kConditionDims}),
                      c2 = torch::randn({3, kConditionDims});
  const torch::Tensor v1 = pose(x, t, c1);
  EXPECT_EQ(v1.sizes(), torch::IntArrayRef({3, kPoseDims}));
  EXPECT_GT((v1 - pose(x, t, c2)).abs().max().item<double>(), 1e-4);
  EXPECT_GT((v1 - pose(x, torch::full({3}, 0.7f), c1)).abs().max().item<double>(), 1e-4);

  const torch::Tensor xv = torch::randn({2, 1, kVoxels, kVoxels, kVoxels});
  const torch::Tensor obs = torch::zeros({2, kTensorChannels, kVoxels, kVoxels, kVoxels});
  const torch::Tensor tv = torch::full({2}, 0.5f);
  const torch::Tensor f1 = torch::randn({2, kConditionDims}),
                      f2 = torch::randn({2, kConditionDims});
  const torch::Tensor w1 = voxel(xv, tv, obs, f1);
  EXPECT_EQ(w1.sizes(), torch::IntArrayRef({2, 1, kVoxels, kVoxels, kVoxels}));
  EXPECT_GT((w1 - voxel(xv, tv, obs, f2)).abs().max().item<double>(), 1e-4);

  // The oneDNN path (Predictor's) gives the reference path's numbers.
  const torch::Tensor w2 = voxel(xv, tv, obs, f1, ConvPath::kOneDnn);
  EXPECT_LT((w1 - w2).abs().max().item<double>(), 1e-4 * (1 + w1.abs().max().item<double>()));
  VoxelEncoder encoder;
  const torch::Tensor o1 = torch::rand({2, kTensorChannels, kVoxels, kVoxels, kVoxels});
  EXPECT_LT((encoder(o1) - encoder(o1, ConvPath::kOneDnn)).abs().max().item<double>(), 1e-4);

  EXPECT_EQ(RgbEncoder()(torch::zeros({2, 3, kRgbCropSize, kRgbCropSize})).sizes(),
            torch::IntArrayRef({2, kConditionDims}));
  EXPECT_EQ(PointEncoder()(torch::zeros({2, kPointCount, 3})).sizes(),
            torch::IntArrayRef({2, kConditionDims}));
  EXPECT_EQ(VoxelEncoder()(obs).sizes(), torch::IntArrayRef({2, kConditionDims}));
}

TEST(MethodTest, CheckpointsRoundTripAndRefuseAnotherMethod) {
  const std::string dir = FreshDir("checkpoints");
  const std::vector<VoxelSample> samples = Samples(1);
  const Batch one = MakeBatch(samples, {{kBladeOnly, false}});
  for (MethodId id : AllMethods()) {
    const auto a = MakeMethodModel(id, 1);
    const std::string path = dir + "/" + a->info().cli + ".vvckpt";
    CheckpointMeta meta;
    meta.epochs_done = 3;
    SaveCheckpoint(path, a->weights(), a->Descriptor(), nullptr, meta);
    EXPECT_EQ(ReadCheckpointArchitecture(path), a->Descriptor());
    const auto b = MakeMethodModel(id, 2);
    EXPECT_EQ(LoadCheckpoint(path, b->weights(), b->Descriptor()).epochs_done, 3);
    const auto pa = a->weights().parameters(), pb = b->weights().parameters();
    ASSERT_EQ(pa.size(), pb.size());
    for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i]));

    Predictor predictor(path);
    EXPECT_EQ(predictor.method().id, id);
    const ExtractedPoses direct = a->Predict(one, BladeSpec{}, Quick());
    const ExtractedPoses loaded = predictor.Predict(samples[0], BladeSpec{}, Quick());
    ASSERT_EQ(direct.top_k.size(), loaded.top_k.size());
    for (size_t i = 0; i < direct.top_k.size(); ++i) {
      EXPECT_TRUE(direct.top_k[i].placement.X_BP.isApprox(loaded.top_k[i].placement.X_BP, 1e-6))
          << a->info().cli;
    }
    for (MethodId other : AllMethods()) {
      if (other == id) continue;
      const auto c = MakeMethodModel(other, 0);
      try {
        LoadCheckpoint(path, c->weights(), c->Descriptor());
        ADD_FAILURE() << a->info().cli << " loaded as " << c->info().cli;
      } catch (const InputError& e) {
        EXPECT_THAT(e.what(), HasSubstr(path + ": architecture = \"" + a->Descriptor() +
                                        "\", another network architecture"));
      }
    }
  }
}

TEST(MethodTest, VoxelFmVoxelAndItsBceVariantDifferInTheLossAlone) {
  const auto focal = MakeMethodModel(MethodId::kVoxelFmVoxel, 3);
  const auto bce = MakeMethodModel(MethodId::kVoxelFmVoxelBce, 3);
  // One network and one weight seed: a BCE run repeats a Voxel-FM-Voxel/v2 run.
  EXPECT_EQ(WeightsDigest(focal->weights()), WeightsDigest(bce->weights()));
  std::string a = focal->Descriptor(), b = bce->Descriptor();
  a.replace(a.find("/v3"), 3, "/v2");
  a.replace(a.find("loss focal+3dice"), 16, "loss bce");
  EXPECT_EQ(a, b);
  // The same flow pairs (same noise stream), other losses.
  const Batch batch = TrainBatch(Samples(2));
  Rng r1(5), r2(5);
  const double lf = focal->Loss(batch, &r1, ConvPath::kReference).item<double>();
  const double lb = bce->Loss(batch, &r2, ConvPath::kReference).item<double>();
  EXPECT_NE(lf, lb);
  // Mean BCE of untrained logits: between 0 and that of a logit of ±10 everywhere.
  EXPECT_GT(lb, 0);
  EXPECT_LT(lb, 10);
}

TEST(MethodTest, FlowPredictionsRepeatForASeedAndDifferAcrossSeeds) {
  const std::vector<VoxelSample> samples = Samples(1);
  const Batch one = MakeBatch(samples, {{kBladeOnly, false}});
  for (MethodId id : {MethodId::kPcFm, MethodId::kVoxelFmVoxel}) {
    const auto m = MakeMethodModel(id, 1);
    InferenceOptions o = Quick();
    const ExtractedPoses a = m->Predict(one, BladeSpec{}, o), b = m->Predict(one, BladeSpec{}, o);
    o.seed = 1;
    const ExtractedPoses c = m->Predict(one, BladeSpec{}, o);
    bool differs = false;
    for (size_t i = 0; i < a.candidates.size(); ++i) {
      EXPECT_TRUE(a.candidates[i].placement.X_BP.isApprox(b.candidates[i].placement.X_BP, 0));
      differs |= i >= c.candidates.size() ||
                 !a.candidates[i].placement.X_BP.isApprox(c.candidates[i].placement.X_BP, 1e-9);
    }
    EXPECT_TRUE(differs || a.candidates.size() != c.candidates.size()) << Info(id).cli;
  }
}

TEST(MethodTest, TrainerTrainsEveryBaselineAndRefusesToMixMethods) {
  std::vector<VoxelSample> samples = Samples(6);
  const MemorySampleSource source(samples);
  for (MethodId id : {MethodId::kRgbFm, MethodId::kPcFm, MethodId::kVoxelFmPose,
                      MethodId::kVoxelFmVoxel, MethodId::kVoxelFmVoxelBce, MethodId::kVvDistill}) {
    TrainOptions o;
    o.out_dir = FreshDir(std::string("train_") + Info(id).cli);
    o.epochs = 1;
    o.batch = 3;
    o.lr = 1e-3;
    o.threads = 2;
    o.val_fraction = 0.3;
    o.method = id;
    const auto history = Train(source, o);
    ASSERT_EQ(history.size(), 1u);
    EXPECT_TRUE(std::isfinite(history[0].train_loss)) << Info(id).cli;
    // Only the occupancy methods that reconstruct (not sample) O_blade report Dice.
    EXPECT_EQ(std::isnan(history[0].val_blade_dice), id != MethodId::kVvDistill) << Info(id).cli;
    EXPECT_EQ(Predictor(o.out_dir).method().id, id);

    TrainOptions vv = o;
    vv.method = MethodId::kVulcanVoxel;
    vv.epochs = 2;
    try {
      Train(source, vv);
      ADD_FAILURE();
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()),
                CheckpointPath(o.out_dir) + ": architecture = " + Info(id).cli + ", the run in " +
                    o.out_dir + " was trained with --method " + Info(id).cli +
                    ", not --method vulcanvoxel; use a new --out");
    }
  }
}

TEST(MethodTest, SameSeedSameWeightsAndLosses) {
  // The checkpoint bytes differ by the measured samples/s; everything learnt must not.
  const MemorySampleSource source(Samples(4));
  std::vector<EpochStats> history[2];
  std::unique_ptr<MethodModel> models[2];
  for (int run = 0; run < 2; ++run) {
    TrainOptions o;
    o.out_dir = FreshDir("repeat" + std::to_string(run));
    o.epochs = 1;
    o.batch = 2;
    o.threads = 2;
    o.val_fraction = 0;
    o.method = MethodId::kVoxelFmPose;
    history[run] = Train(source, o);
    models[run] = MakeMethodModel(o.method, 99);
    LoadCheckpoint(CheckpointPath(o.out_dir), models[run]->weights(), models[run]->Descriptor());
  }
  EXPECT_EQ(history[0].at(0).train_loss, history[1].at(0).train_loss);
  const auto pa = models[0]->weights().parameters(), pb = models[1]->weights().parameters();
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i])) << i;
}

}  // namespace
}  // namespace stowsim::model
