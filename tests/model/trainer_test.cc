// The trainer: files, resume, reproducibility and option errors, on tiny
// synthetic data (a few seconds).
#include "model/trainer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"
#include "tests/model/synthetic.h"

namespace stowsim::model {
namespace {

namespace fs = std::filesystem;

std::string FreshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "stowsim_trainer_test" / name;
  fs::remove_all(dir);
  return dir.string();
}

/// Four training and two validation episodes (by IsValidationEpisode at 0.3).
MemorySampleSource TinySource() {
  std::vector<VoxelSample> samples;
  int train = 0, val = 0;
  for (uint64_t e = 0; train < 4 || val < 2; ++e) {
    const bool is_val = IsValidationEpisode(e, 0.3);
    if (is_val ? val >= 2 : train >= 4) continue;
    (is_val ? val : train) += 1;
    VoxelSample s = testing::MakeScene(100 + e).sample;
    s.episode = e;
    samples.push_back(s);
  }
  return MemorySampleSource(samples);
}

TrainOptions Options(const std::string& dir, int epochs) {
  TrainOptions o;
  o.out_dir = dir;
  o.epochs = epochs;
  o.batch = 2;
  o.lr = 1e-3;
  o.threads = 2;
  o.seed = 4;
  o.val_fraction = 0.3;
  return o;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(TrainerTest, SplitIsAFixedFractionOfEpisodes) {
  int val = 0;
  for (uint64_t e = 0; e < 10000; ++e) val += IsValidationEpisode(e, 0.1);
  EXPECT_NEAR(val, 1000, 150);
  EXPECT_EQ(IsValidationEpisode(12345, 0.1), IsValidationEpisode(12345, 0.1));
  EXPECT_FALSE(IsValidationEpisode(3, 0.0));
}

TEST(TrainerTest, ResumedRunEqualsUninterruptedRun) {
  const MemorySampleSource source = TinySource();
  const std::string a = FreshDir("a"), b = FreshDir("b");
  const auto full = Train(source, Options(a, 2));
  Train(source, Options(b, 1));
  int progress_calls = 0;
  TrainCallbacks callbacks;
  callbacks.progress = [&](const TrainProgress& p) {
    ++progress_calls;
    EXPECT_EQ(p.epoch, 2);
    EXPECT_EQ(p.total, 4u);
  };
  const auto resumed = Train(source, Options(b, 2), callbacks);
  EXPECT_EQ(progress_calls, 2);  // only epoch 2 ran: 4 samples in batches of 2
  ASSERT_EQ(full.size(), 2u);
  ASSERT_EQ(resumed.size(), 2u);
  EXPECT_EQ(full[1].train_loss, resumed[1].train_loss);
  EXPECT_EQ(full[1].val_loss, resumed[1].val_loss);
  VulcanVoxel wa, wb;
  LoadCheckpoint(CheckpointPath(a), wa);
  LoadCheckpoint(CheckpointPath(b), wb);
  const auto pa = wa->parameters(), pb = wb->parameters();
  for (size_t i = 0; i < pa.size(); ++i)
    EXPECT_TRUE(torch::equal(pa[i], pb[i])) << "parameter " << i;
  const std::string log = Slurp(a + "/log.csv");
  EXPECT_EQ(log.substr(0, log.find('\n')),
            "epoch,train_loss,val_loss,val_blade_dice,val_blade_iou,lr,samples_per_s");
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 3);
}

TEST(TrainerTest, RefusesToResumeWithAnotherSeed) {
  const MemorySampleSource source = TinySource();
  const std::string dir = FreshDir("seed");
  Train(source, Options(dir, 1));
  TrainOptions other = Options(dir, 2);
  other.seed = 5;
  try {
    Train(source, other);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              CheckpointPath(dir) + ": seed = 4, the run in " + dir +
                  " was started with it, not 5; use the same options or a new --out");
  }
}

TEST(TrainerTest, RecordsItsDataAndRefusesToResumeOnOtherDataVersions) {
  const MemorySampleSource source = TinySource();
  const std::string dir = FreshDir("versions");
  TrainOptions first = Options(dir, 1);
  first.data.data_versions = {2};
  first.data.voxel_grid = "a grid";
  Train(source, first);
  EXPECT_EQ(ReadCheckpointMeta(CheckpointPath(dir)).data.data_versions, std::vector<int64_t>({2}));
  TrainOptions next = Options(dir, 2);
  next.data.data_versions = {3};
  try {
    Train(source, next);
    FAIL() << "resumed on data version 3";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), CheckpointPath(dir) + ": data_versions = 2, the run in " +
                                         dir +
                                         " was trained on that data, this data is 3; use a new "
                                         "--out, or --allow-mixed-versions to continue on it");
  }
  next.allow_mixed_versions = true;
  Train(source, next);
  const CheckpointMeta both = ReadCheckpointMeta(CheckpointPath(dir));
  EXPECT_EQ(both.epochs_done, 2);
  EXPECT_EQ(both.data.data_versions, std::vector<int64_t>({2, 3}));
}

TEST(TrainerTest, RefusesToResumeFromAWeightsOnlyExport) {
  const MemorySampleSource source = TinySource();
  const std::string run = FreshDir("export_run"), exported = FreshDir("export_out");
  Train(source, Options(run, 1));
  fs::create_directories(exported);
  ExportWeightsOnly(CheckpointPath(run), CheckpointPath(exported));
  try {
    Train(source, Options(exported, 2));
    FAIL() << "continued from a weights-only checkpoint";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), CheckpointPath(exported) +
                                         ": weights_only = true, an exported model (stowsim "
                                         "export-model) holds no optimizer state to continue "
                                         "training from; train into a new --out");
  }
}

/// Every parameter of the checkpoint at `path` (VulcanVoxel), for bitwise comparison.
uint64_t DigestOf(const std::string& path) {
  VulcanVoxel net;
  LoadCheckpoint(path, net);
  return WeightsDigest(*net);
}

TEST(TrainerTest, TheBestCheckpointHoldsTheWeightsOfTheEpochWithTheLowestValidationLoss) {
  const MemorySampleSource source = TinySource();
  const std::string dir = FreshDir("best"), again = FreshDir("best_again");
  // Large steps, so that the validation loss need not fall every epoch: here
  // (this CPU) epoch 2 is worse than epoch 1.
  TrainOptions o = Options(dir, 2);
  o.lr = 3e-2;
  const auto history = Train(source, o);
  const int best = BestEpoch(history);
  ASSERT_GE(best, 1);
  const CheckpointMeta meta = ReadCheckpointMeta(BestCheckpointPath(dir));
  EXPECT_EQ(meta.epochs_done, best);
  EXPECT_TRUE(meta.weights_only);
  ASSERT_EQ(meta.history.size(), static_cast<size_t>(best));
  for (const EpochStats& e : history) {
    // Lower than every epoch before it, no higher than any after it.
    if (e.epoch < best) {
      EXPECT_GT(e.val_loss, history[best - 1].val_loss) << e.epoch;
    } else if (e.epoch > best) {
      EXPECT_GE(e.val_loss, history[best - 1].val_loss) << e.epoch;
    }
  }
  // The same run stopped at that epoch ends with exactly those weights.
  TrainOptions to_best = o;
  to_best.out_dir = again;
  to_best.epochs = best;
  Train(source, to_best);
  EXPECT_EQ(DigestOf(BestCheckpointPath(dir)), DigestOf(CheckpointPath(again)));
}

TEST(TrainerTest, AKilledRunResumesItsScheduleExactly) {
  const MemorySampleSource source = TinySource();
  for (LrSchedule schedule : {LrSchedule::kCosine, LrSchedule::kPlateau}) {
    SCOPED_TRACE(ScheduleName(schedule));
    const std::string a = FreshDir("schedule_a"), b = FreshDir("schedule_b");
    TrainOptions o = Options(a, 4);
    o.threads = 1;
    o.lr = 3e-2;
    o.schedule.schedule = schedule;
    o.schedule.lr_patience = 1;
    const auto full = Train(source, o);
    // Killed right after epoch 2's checkpoint, then run again with the same options.
    TrainOptions killed = o;
    killed.out_dir = b;
    TrainCallbacks kill;
    kill.epoch_end = [](const EpochStats& e) {
      if (e.epoch == 2) throw std::runtime_error("killed");
    };
    EXPECT_THROW(Train(source, killed, kill), std::runtime_error);
    const auto resumed = Train(source, killed);
    ASSERT_EQ(full.size(), 4u);
    ASSERT_EQ(resumed.size(), 4u);
    for (size_t i = 0; i < 4; ++i) {
      EXPECT_EQ(full[i].lr, resumed[i].lr) << "epoch " << i + 1;
      EXPECT_EQ(full[i].val_loss, resumed[i].val_loss) << "epoch " << i + 1;
      EXPECT_DOUBLE_EQ(full[i].lr,
                       EpochLearningRate(o.schedule, o.lr, static_cast<int>(i) + 1, 4, full));
    }
    if (schedule == LrSchedule::kCosine) {
      EXPECT_LT(full[3].lr, full[0].lr);
    }
    EXPECT_EQ(DigestOf(CheckpointPath(a)), DigestOf(CheckpointPath(b)));
  }
}

TEST(TrainerTest, TrainingStopsAtTheFirstEpochItsStoppingRuleNames) {
  const MemorySampleSource source = TinySource();
  const std::string dir = FreshDir("patience");
  TrainOptions o = Options(dir, 8);
  o.lr = 3e-2;
  o.schedule.patience = 1;
  const auto history = Train(source, o);
  ASSERT_FALSE(history.empty());
  EXPECT_TRUE(DecideStop(o.schedule, o.epochs, history).stop);
  for (size_t n = 0; n < history.size(); ++n) {
    const std::vector<EpochStats> before(history.begin(), history.begin() + static_cast<long>(n));
    EXPECT_FALSE(DecideStop(o.schedule, o.epochs, before).stop) << "after epoch " << n;
  }
  // Run again, it trains nothing more.
  int batches = 0;
  TrainCallbacks count;
  count.progress = [&](const TrainProgress&) { ++batches; };
  EXPECT_EQ(Train(source, o, count).size(), history.size());
  EXPECT_EQ(batches, 0);
}

TEST(TrainerTest, ABf16RunRecordsItsPrecisionAndRefusesToResumeInFloat32) {
  const MemorySampleSource source = TinySource();
  const std::string dir = FreshDir("bf16");
  TrainOptions o = Options(dir, 1);
  o.precision = Precision::kBFloat16;
  const auto history = Train(source, o);
  ASSERT_EQ(history.size(), 1u);
  EXPECT_TRUE(std::isfinite(history[0].train_loss));
  EXPECT_TRUE(std::isfinite(history[0].val_loss));
  EXPECT_EQ(ReadCheckpointMeta(CheckpointPath(dir)).precision, "bf16");
  TrainOptions more = Options(dir, 2);
  try {
    Train(source, more);
    FAIL() << "resumed a bf16 run in float32";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              CheckpointPath(dir) + ": precision = bf16, the run in " + dir +
                  " was started with it, not fp32; use the same options or a new --out");
  }
  more.precision = Precision::kBFloat16;
  EXPECT_EQ(Train(source, more).size(), 2u);
  // A float32 run records fp32.
  const std::string plain = FreshDir("fp32");
  Train(source, Options(plain, 1));
  EXPECT_EQ(ReadCheckpointMeta(CheckpointPath(plain)).precision, "fp32");
}

TEST(TrainerTest, RefusesToResumeWithAnotherSchedule) {
  const MemorySampleSource source = TinySource();
  const std::string dir = FreshDir("other_schedule");
  TrainOptions o = Options(dir, 3);
  o.schedule.schedule = LrSchedule::kCosine;
  TrainCallbacks stop_after_one;
  stop_after_one.epoch_end = [](const EpochStats&) { throw std::runtime_error("killed"); };
  EXPECT_THROW(Train(source, o, stop_after_one), std::runtime_error);
  TrainOptions longer = o;
  longer.epochs = 6;
  try {
    Train(source, longer);
    FAIL() << "resumed a cosine schedule over another length";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              CheckpointPath(dir) + ": max_epochs = 3, the run in " + dir +
                  " was started with it, not --max-epochs 6; its learning rates depend on it "
                  "(use a new --out)");
  }
  TrainOptions constant = o;
  constant.schedule.schedule = LrSchedule::kConstant;
  try {
    Train(source, constant);
    FAIL() << "resumed a cosine run with a constant rate";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              CheckpointPath(dir) + ": schedule = cosine, the run in " + dir +
                  " was started with it, not --schedule constant; its learning rates depend on "
                  "it (use a new --out)");
  }
}

TEST(TrainerTest, BadOptionsAreInputErrors) {
  const MemorySampleSource source = TinySource();
  TrainOptions o = Options(FreshDir("bad"), 1);
  o.batch = 0;
  try {
    Train(source, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "command line: --batch = 0, must be >= 1");
  }
  o.batch = 2;
  o.schedule.patience = 3;
  o.val_fraction = 0;
  try {
    Train(source, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "command line: --patience = 3, stops on the validation loss, so it needs "
                 "--val-fraction > 0");
  }
  try {
    ParseDevice("tpu");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "command line: --device = tpu, must be cpu or cuda");
  }
  if (!torch::cuda::is_available()) {
    try {
      ParseDevice("cuda");
      FAIL();
    } catch (const InputError& e) {
      EXPECT_STREQ(e.what(),
                   "command line: --device = cuda, CUDA is not available to this libtorch "
                   "build; use --device cpu");
    }
  }
}

}  // namespace
}  // namespace stowsim::model
