// `stowsim predict` as a user runs it, on a tiny generated dataset and a
// 1-epoch model: a prediction file with one entry per episode of the dataset,
// its inputs text and a measured inference time;
// a damaged checkpoint or a missing dataset gives one stderr line naming the
// file, exit code 2, and leaves no prediction file behind; a missing directory
// of --out is created, one that cannot be is refused before any prediction;
// `export-model` writes a weights-only model that predicts exactly as its
// run and that training cannot continue from, and predicting on data of
// another data version than the model's warns in one line; `--rgbd` on the
// folder `export-episode` writes predicts what the shard's episode gives,
// segments a view without a mask from its depth, and refuses a bad view with
// one line.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/voxel_grid.h"
#include "io/dataset.h"
#include "io/predictions.h"
#include "io/rgbd_view.h"
#include "tests/testing/data_version.h"
#include "tests/testing/run_stowsim.h"

namespace stowsim {
namespace {

namespace fs = std::filesystem;
using ::testing::EndsWith;
using ::testing::HasSubstr;
using testing::ReadBytes;
using testing::RunStowsim;
using ::testing::StartsWith;
using testing::StowsimResult;

size_t Lines(const std::string& text) { return std::count(text.begin(), text.end(), '\n'); }

/// Nothing in `dir` but what the test made: no prediction file, no temporary.
void ExpectNoPredictionLeft(const std::string& dir, const std::string& out) {
  EXPECT_FALSE(fs::exists(out)) << out;
  for (const auto& entry : fs::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos)
        << "a failed run leaves no temporary: " << entry.path();
  }
}

class PredictCliTest : public ::testing::Test {
 protected:
  /// A 2-episode dataset and a 1-epoch model in a directory of this test's own
  /// (CTest runs the tests of a file in parallel).
  void SetUp() override {
    base_ = ::testing::TempDir() + "/predict_cli_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(base_);
    const std::string sparse = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/sparse.yaml";
    const StowsimResult gen =
        RunStowsim("generate --config " + sparse +
                   " --episodes 2 --seed 3 --quiet --no-replay --out " + data());
    ASSERT_EQ(gen.exit_code, 0) << gen.out;
    // Not --quiet: the training progress is one bar per epoch on stderr.
    train_ = RunStowsim("train --data " + data() + " --out " + base_ +
                        "/run --epochs 1 --batch 2 --threads 1 --seed 1 --val-fraction 0");
    ASSERT_EQ(train_.exit_code, 0) << train_.out;
  }

  std::string data() const { return base_ + "/data"; }
  std::string out() const { return base_ + "/pred.h5"; }

  std::string base_;
  StowsimResult train_;
};

TEST_F(PredictCliTest, WritesOnePredictionPerEpisode) {
  EXPECT_THAT(train_.err, HasSubstr("epoch 1/1 ["));
  EXPECT_THAT(train_.err, HasSubstr("epoch 1: train loss"));
  const StowsimResult r = RunStowsim("predict --model " + base_ + "/run --data " + data() +
                                     " --out " + out() + " --k 3 --candidates 10 --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr(out() + ": 2 episodes, top 3 and up to 10 candidates each"));
  // stderr is not a terminal here, so the one bar prints a line per tenth.
  EXPECT_THAT(r.err, StartsWith("predict ["));
  EXPECT_THAT(r.err, HasSubstr("] 2/2 episodes"));

  const io::PredictionFile file = io::ReadPredictions(out());
  EXPECT_EQ(file.method, "VulcanVoxel");
  EXPECT_EQ(file.k, 3);
  EXPECT_EQ(file.inputs, "6 × 32³ voxels → O_blade (masked autoencoder) → pose");
  EXPECT_GT(file.inference_ms, 0) << "a measured time per episode (NaN fails too)";
  std::set<uint64_t> dataset_episodes, predicted;
  for (const std::string& shard : io::ListShards(data())) {
    for (const auto& e : io::ReadShardSummary(shard)) dataset_episodes.insert(e.index);
  }
  for (const io::EpisodePrediction& e : file.episodes) {
    predicted.insert(e.episode);
    EXPECT_FALSE(e.content_hash.empty()) << "episode " << e.episode;
    EXPECT_LE(e.top_k.size(), 3u) << "episode " << e.episode;
  }
  EXPECT_EQ(file.episodes.size(), 2u);
  EXPECT_EQ(predicted, dataset_episodes);
}

TEST_F(PredictCliTest, NameSetsTheRowTheFileGivesInReports) {
  const StowsimResult r = RunStowsim("predict --model " + base_ + "/run --data " + data() +
                                     " --k 3 --candidates 10 --threads 1 --quiet --name 'VV small'"
                                     " --out " +
                                     out());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(io::ReadPredictions(out()).method, "VV small");
}

TEST_F(PredictCliTest, DamagedCheckpointIsOneLineExit2AndNoFile) {
  std::string checkpoint = ReadBytes(base_ + "/run/checkpoint.vvckpt");
  ASSERT_FALSE(checkpoint.empty());
  checkpoint[checkpoint.size() / 2] ^= 0x40;
  const std::string bad = base_ + "/damaged.vvckpt";
  std::ofstream(bad, std::ios::binary) << checkpoint;
  const StowsimResult r =
      RunStowsim("predict --model " + bad + " --data " + data() + " --out " + out() + " --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, StartsWith("error: " + bad + ": xxh3-64 = "));
  EXPECT_THAT(r.err, EndsWith("the checkpoint is damaged\n"));
  EXPECT_EQ(Lines(r.err), 1u) << r.err;
  ExpectNoPredictionLeft(base_, out());
}

TEST_F(PredictCliTest, MissingDatasetIsOneLineExit2AndNoFile) {
  const std::string missing = base_ + "/no-such-dataset";
  const StowsimResult r = RunStowsim("predict --model " + base_ + "/run --data " + missing +
                                     " --out " + out() + " --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, StartsWith("error: " + missing + ": "));
  EXPECT_EQ(Lines(r.err), 1u) << r.err;
  ExpectNoPredictionLeft(base_, out());
}

TEST_F(PredictCliTest, OutInAMissingDirectoryCreatesIt) {
  const std::string out = base_ + "/preds/new/pred.h5";
  const StowsimResult r = RunStowsim("predict --model " + base_ + "/run --data " + data() +
                                     " --out " + out + " --quiet --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(io::ReadPredictions(out).episodes.size(), 2u);
}

TEST_F(PredictCliTest, OutUnderAFileIsOneLineExit2BeforeAnyPrediction) {
  const std::string file = base_ + "/not-a-directory";
  std::ofstream(file) << "a file where the directory would go";
  const std::string out = file + "/pred.h5";
  const StowsimResult r = RunStowsim("predict --model " + base_ + "/run --data " + data() +
                                     " --out " + out + " --threads 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, StartsWith("error: " + file + ": --out = " + out +
                                ", its directory must exist or be creatable"));
  EXPECT_EQ(Lines(r.err), 1u) << "no progress bar: nothing was predicted\n" << r.err;
  EXPECT_EQ(ReadBytes(file), "a file where the directory would go");
}

TEST_F(PredictCliTest, EveryBaselineTrainsPredictsAndEvaluates) {
  // One epoch and a few flow samples each: the files must read and evaluate,
  // one row per method beside VulcanVoxel's.
  std::string preds = " --pred " + out();
  ASSERT_EQ(RunStowsim("predict --model " + base_ + "/run --data " + data() + " --out " + out() +
                       " --threads 1 --quiet")
                .exit_code,
            0);
  const std::pair<const char*, const char*> methods[] = {
      {"rgb-fm", "RGB FM"},
      {"pc-fm", "PC FM"},
      {"voxel-fm-pose", "Voxel FM Pose"},
      {"voxel-fm-voxel", "Voxel FM Voxel"},
      {"voxel-fm-voxel-bce", "Voxel FM Voxel (BCE)"}};
  for (const auto& [cli, name] : methods) {
    const std::string run = base_ + "/run_" + cli, file = base_ + "/pred_" + cli + ".h5";
    const StowsimResult t =
        RunStowsim("train --method " + std::string(cli) + " --data " + data() + " --out " + run +
                   " --epochs 1 --batch 2 --threads 1 --val-fraction 0 --quiet");
    ASSERT_EQ(t.exit_code, 0) << t.out;
    EXPECT_THAT(t.out, HasSubstr(std::string("train ") + name + ": 2 episodes"));
    const StowsimResult p = RunStowsim("predict --model " + run + " --data " + data() + " --out " +
                                       file + " --samples 6 --steps 3 --threads 1 --quiet");
    ASSERT_EQ(p.exit_code, 0) << p.out;
    EXPECT_THAT(p.out, HasSubstr(std::string("(") + name + ", "));
    const io::PredictionFile f = io::ReadPredictions(file);
    EXPECT_EQ(f.method, name);
    EXPECT_THAT(f.inputs, HasSubstr("6 samples × 3 Euler steps"));
    ASSERT_EQ(f.episodes.size(), 2u);
    for (const auto& e : f.episodes) EXPECT_EQ(e.top_k.size(), 5u) << cli;
    preds += " --pred " + file;
  }
  const StowsimResult e = RunStowsim("evaluate --data " + data() + preds + " --out " + base_ +
                                     "/report --no-replay --quiet");
  ASSERT_EQ(e.exit_code, 0) << e.out << e.err;
  const std::string tables = ReadBytes(base_ + "/report/tables.md");
  for (const char* row :
       {"| VulcanVoxel |", "| RGB FM |", "| PC FM |", "| Voxel FM Pose |", "| Voxel FM Voxel |"}) {
    EXPECT_THAT(tables, HasSubstr(row));
  }
}

TEST_F(PredictCliTest, DistillTeachesAStudentThatPredictsFromRgb) {
  const std::string student = base_ + "/student";
  const std::string distill = "distill --teacher " + base_ + "/run --data " + data() + " --out " +
                              student + " --batch 2 --threads 1 --val-fraction 0 --quiet";
  const StowsimResult first = RunStowsim(distill + " --epochs 1");
  ASSERT_EQ(first.exit_code, 0) << first.out << first.err;
  EXPECT_THAT(first.out, HasSubstr("Ô_blade of 2 episodes into " + student + "/teacher.h5"));
  EXPECT_THAT(first.out, HasSubstr("train VV Distill: 2 episodes"));
  // Resumed: the cache is reused, training continues to epoch 2.
  const StowsimResult second = RunStowsim(distill + " --epochs 2");
  ASSERT_EQ(second.exit_code, 0) << second.out << second.err;
  EXPECT_THAT(second.out, HasSubstr("cached Ô_blade of 2 episodes"));
  EXPECT_THAT(second.out, HasSubstr("2 epochs"));
  const StowsimResult p = RunStowsim("predict --model " + student + " --data " + data() +
                                     " --out " + out() + " --threads 1 --quiet");
  ASSERT_EQ(p.exit_code, 0) << p.out << p.err;
  const io::PredictionFile f = io::ReadPredictions(out());
  EXPECT_EQ(f.method, "VV Distill");
  EXPECT_EQ(f.teacher, "VulcanVoxel");
  ASSERT_EQ(f.episodes.size(), 2u);
  for (const auto& e : f.episodes) {
    EXPECT_FALSE(e.top_k.empty());
    EXPECT_EQ(e.blade_occupancy.size(), static_cast<size_t>(kVoxelCount));
  }
  // With the teacher's file beside it, the report has the distillation table.
  const std::string teacher = base_ + "/teacher.h5";
  ASSERT_EQ(RunStowsim("predict --model " + base_ + "/run --data " + data() + " --out " + teacher +
                       " --threads 1 --quiet")
                .exit_code,
            0);
  const StowsimResult e =
      RunStowsim("evaluate --data " + data() + " --pred " + teacher + " --pred " + out() +
                 " --out " + base_ + "/report --no-replay --quiet");
  ASSERT_EQ(e.exit_code, 0) << e.out << e.err;
  const std::string tables = ReadBytes(base_ + "/report/tables.md");
  const size_t at = tables.find("## Distillation");
  ASSERT_NE(at, std::string::npos) << tables;
  EXPECT_NE(tables.find("| VV Distill |", at), std::string::npos);
}

TEST_F(PredictCliTest, DistillRefusesAnotherTeacherAndDataWithoutPerception) {
  const std::string pose = base_ + "/run_pose";
  ASSERT_EQ(RunStowsim("train --method voxel-fm-pose --data " + data() + " --out " + pose +
                       " --epochs 1 --batch 2 --threads 1 --val-fraction 0 --quiet")
                .exit_code,
            0);
  const StowsimResult r = RunStowsim("distill --teacher " + pose + " --data " + data() + " --out " +
                                     base_ + "/s1 --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(Lines(r.err), 1u) << r.err;
  EXPECT_THAT(r.err, HasSubstr(pose + "/checkpoint.vvckpt: architecture = Voxel FM Pose, the "
                                      "teacher must be a VulcanVoxel checkpoint"));
  EXPECT_FALSE(fs::exists(base_ + "/s1/checkpoint.vvckpt"));

  const std::string bare = base_ + "/bare";
  const std::string sparse = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/sparse.yaml";
  ASSERT_EQ(RunStowsim("generate --config " + sparse +
                       " --episodes 1 --seed 4 --quiet --no-replay --no-perception --out " + bare)
                .exit_code,
            0);
  const StowsimResult n = RunStowsim("distill --teacher " + base_ + "/run --data " + bare +
                                     " --out " + base_ + "/s2 --quiet");
  EXPECT_EQ(n.exit_code, 2);
  EXPECT_EQ(Lines(n.err), 1u) << n.err;
  EXPECT_THAT(n.err, HasSubstr("perception"));
  EXPECT_THAT(n.err, HasSubstr(bare + "/shard-"));
  EXPECT_FALSE(fs::exists(base_ + "/s2/checkpoint.vvckpt"));
}

/// The placements and Ô_blade of two prediction files, episode by episode.
void ExpectSamePredictions(const std::string& a, const std::string& b) {
  const io::PredictionFile fa = io::ReadPredictions(a);
  const io::PredictionFile fb = io::ReadPredictions(b);
  ASSERT_EQ(fa.episodes.size(), fb.episodes.size());
  for (size_t e = 0; e < fa.episodes.size(); ++e) {
    const io::EpisodePrediction &pa = fa.episodes[e], &pb = fb.episodes[e];
    EXPECT_EQ(pa.blade_occupancy, pb.blade_occupancy) << "episode " << e;
    ASSERT_EQ(pa.top_k.size(), pb.top_k.size());
    for (size_t k = 0; k < pa.top_k.size(); ++k) {
      EXPECT_TRUE(pa.top_k[k].placement.X_BP.matrix() == pb.top_k[k].placement.X_BP.matrix());
      EXPECT_EQ(pa.top_k[k].placement.extension, pb.top_k[k].placement.extension);
      EXPECT_EQ(pa.top_k[k].score, pb.top_k[k].score);
    }
  }
}

TEST_F(PredictCliTest, AnExportedModelPredictsAsItsRunAndCannotBeTrainedOn) {
  const std::string run = base_ + "/run", model = base_ + "/model";
  const StowsimResult r = RunStowsim("export-model " + run + " --out " + model);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith(model + "/checkpoint.vvckpt: VulcanVoxel, 1 epochs"));
  EXPECT_THAT(r.out, HasSubstr("data version " + std::to_string(io::kDataVersion)));
  // Adam's two moments per weight are gone: about a third of the run's file.
  EXPECT_LT(fs::file_size(model + "/checkpoint.vvckpt") * 2,
            fs::file_size(run + "/checkpoint.vvckpt"));
  EXPECT_TRUE(fs::exists(model + "/log.csv"));
  EXPECT_TRUE(fs::exists(model + "/log.png"));

  const std::string predict = " --data " + data() + " --k 3 --candidates 10 --threads 1 --quiet";
  ASSERT_EQ(RunStowsim("predict --model " + run + predict + " --out " + base_ + "/a.h5").exit_code,
            0);
  const StowsimResult b =
      RunStowsim("predict --model " + model + predict + " --out " + base_ + "/b.h5");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(b.err, "") << "the model's data version is the dataset's: no warning";
  ExpectSamePredictions(base_ + "/a.h5", base_ + "/b.h5");

  const StowsimResult more =
      RunStowsim("train --data " + data() + " --out " + model +
                 " --epochs 2 --batch 2 --threads 1 --seed 1 --val-fraction 0 --quiet");
  EXPECT_EQ(more.exit_code, 2);
  EXPECT_EQ(more.err, "error: " + model +
                          "/checkpoint.vvckpt: weights_only = true, an exported model (stowsim "
                          "export-model) holds no optimizer state to continue training from; "
                          "train into a new --out\n");

  const StowsimResult self = RunStowsim("export-model " + run + " --out " + run);
  EXPECT_EQ(self.exit_code, 2);
  EXPECT_EQ(Lines(self.err), 1u) << self.err;
  EXPECT_THAT(self.err, HasSubstr("--out = " + run + ", is the run's own directory"));
  const StowsimResult missing = RunStowsim("export-model " + base_ + "/none --out " + model);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(missing.err, "error: " + base_ +
                             "/none: checkpoint = (missing), must be a checkpoint file or a run "
                             "directory holding checkpoint.vvckpt\n");
}

TEST_F(PredictCliTest, ARunKeepsItsBestEpochAndSaysWhereItStopped) {
  // --val-fraction 0.5 puts one of the two episodes in validation.
  const std::string run = base_ + "/early";
  const StowsimResult r =
      RunStowsim("train --data " + data() + " --out " + run +
                 " --max-epochs 3 --patience 1 --schedule plateau --lr-patience 1 --lr 3e-2 "
                 "--batch 2 --threads 1 --seed 1 --val-fraction 0.5 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string log = ReadBytes(run + "/log.csv");
  EXPECT_THAT(log, StartsWith("epoch,train_loss,val_loss,val_blade_dice,val_blade_iou,lr,"));
  const size_t epochs = Lines(log) - 1;
  ASSERT_GE(epochs, 2u);
  EXPECT_THAT(r.out, HasSubstr(run + ": " + std::to_string(epochs) + " epochs, " +
                               (epochs < 3 ? "early stop: no lower validation loss in the 1 "
                                             "epochs after epoch "
                                           : "reached --max-epochs 3")));
  EXPECT_THAT(r.out, HasSubstr("best (epoch "));
  EXPECT_THAT(r.out, EndsWith(run + "/best.vvckpt\n"));
  ASSERT_TRUE(fs::exists(run + "/best.vvckpt"));
  const StowsimResult p = RunStowsim("predict --model " + run + "/best.vvckpt --data " + data() +
                                     " --k 3 --candidates 10 --threads 1 --quiet --out " + out());
  EXPECT_EQ(p.exit_code, 0) << p.err;
  // Run again: its stopping rule is met, it trains nothing and says the same.
  const StowsimResult again =
      RunStowsim("train --data " + data() + " --out " + run +
                 " --max-epochs 3 --patience 1 --schedule plateau --lr-patience 1 --lr 3e-2 "
                 "--batch 2 --threads 1 --seed 1 --val-fraction 0.5 --quiet");
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(ReadBytes(run + "/log.csv"), log);
  // --patience needs a validation episode.
  const StowsimResult none = RunStowsim("train --data " + data() + " --out " + base_ +
                                        "/none --patience 2 --val-fraction 0.3 --quiet");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_EQ(none.err,
            "error: command line: --patience = 2, stops on the validation loss, and "
            "--val-fraction 0.300000 leaves no validation episode of 2 (need more data or a "
            "larger fraction)\n");
}

TEST_F(PredictCliTest, DataOfAnotherVersionThanTheModelsIsPredictedWithAWarning) {
  // A model trained on the same episodes marked as data version 1.
  testing::CopyDatasetAsVersion(data(), base_ + "/old", 1);
  const std::string old_run = base_ + "/old_run";
  ASSERT_EQ(RunStowsim("train --data " + base_ + "/old --out " + old_run +
                       " --epochs 1 --batch 2 --threads 1 --seed 1 --val-fraction 0 --quiet")
                .exit_code,
            0);
  const StowsimResult r = RunStowsim("predict --model " + old_run + " --data " + data() +
                                     " --out " + out() + " --threads 1 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "warning: " + data() + " holds data version " +
                       std::to_string(io::kDataVersion) +
                       "; the model was trained on data version 1 (docs/dataset.md, Data "
                       "version)\n");
  EXPECT_TRUE(fs::exists(out()));
}

TEST_F(PredictCliTest, AViewFolderPredictsAsItsEpisodeInTheShard) {
  const std::string view = base_ + "/view", run = base_ + "/run";
  ASSERT_EQ(RunStowsim("export-episode --data " + data() + " --episode 1 --out " + view).exit_code,
            0);
  const std::string shard_file = base_ + "/shard.h5";
  ASSERT_EQ(RunStowsim("predict --model " + run + " --data " + data() +
                       " --threads 1 --quiet --out " + shard_file)
                .exit_code,
            0);
  const StowsimResult r = RunStowsim("predict --model " + run + " --rgbd " + view +
                                     " --threads 1 --out " + base_ + "/view.h5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr(base_ + "/view.h5: 1 view, top 5"));
  EXPECT_THAT(r.out, HasSubstr("overlay " + base_ + "/view.png"));
  const io::PredictionFile from_view = io::ReadPredictions(base_ + "/view.h5");
  const io::PredictionFile from_shard = io::ReadPredictions(shard_file);
  ASSERT_EQ(from_view.episodes.size(), 1u);
  const io::EpisodePrediction& a = from_view.episodes[0];
  const io::EpisodePrediction* b = nullptr;
  for (const auto& e : from_shard.episodes) {
    if (e.episode == 1) b = &e;
  }
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(a.blade_occupancy, b->blade_occupancy);
  ASSERT_EQ(a.top_k.size(), b->top_k.size());
  for (size_t k = 0; k < a.top_k.size(); ++k) {
    EXPECT_TRUE(a.top_k[k].placement.X_BP.matrix() == b->top_k[k].placement.X_BP.matrix()) << k;
    EXPECT_EQ(a.top_k[k].placement.extension, b->top_k[k].placement.extension);
  }
  const cv::Mat overlay = cv::imread(base_ + "/view.png", cv::IMREAD_COLOR);
  const cv::Mat rgb = cv::imread(view + "/rgb.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(overlay.empty());
  EXPECT_EQ(overlay.size(), rgb.size());
  EXPECT_GT(cv::norm(overlay, rgb, cv::NORM_L1), 0) << "the placements are drawn";

  // Without mask.png the objects come from the depth alone.
  fs::remove(view + "/mask.png");
  const StowsimResult bare = RunStowsim("predict --model " + run + " --rgbd " + view +
                                        " --threads 1 --out " + base_ + "/bare.h5");
  ASSERT_EQ(bare.exit_code, 0) << bare.err;
  EXPECT_THAT(bare.err, HasSubstr("note: " + view +
                                  " has no mask.png: objects segmented from "
                                  "the depth alone"));
  EXPECT_EQ(io::ReadPredictions(base_ + "/bare.h5").episodes.size(), 1u);
}

TEST_F(PredictCliTest, ABadViewIsOneLineAndExitCode2) {
  const std::string view = base_ + "/view";
  ASSERT_EQ(RunStowsim("export-episode --data " + data() + " --episode 0 --out " + view).exit_code,
            0);
  const std::string predict = "predict --model " + base_ + "/run --quiet --out " + out();
  const auto refused = [&](const std::string& args, const std::string& want) {
    const StowsimResult r = RunStowsim(predict + " " + args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(Lines(r.err), 1u) << r.err;
    EXPECT_THAT(r.err, HasSubstr(want)) << args;
    EXPECT_FALSE(fs::exists(out()));
  };
  refused("", "--data = (none), give a dataset with --data or one view with --rgbd");
  refused("--rgbd " + base_ + "/nowhere", base_ + "/nowhere: directory = (missing)");

  // A colour image of another size than the depth.
  const cv::Mat rgb = cv::imread(view + "/rgb.png", cv::IMREAD_COLOR);
  cv::Mat half;
  cv::resize(rgb, half, cv::Size(rgb.cols / 2, rgb.rows / 2));
  const std::string small = base_ + "/small";
  fs::copy(view, small, fs::copy_options::recursive);
  ASSERT_TRUE(cv::imwrite(small + "/rgb.png", half));
  refused("--rgbd " + small, small + "/depth.npy: size = " + std::to_string(rgb.cols) + " x " +
                                 std::to_string(rgb.rows) + ", must be rgb.png's " +
                                 std::to_string(half.cols) + " x " + std::to_string(half.rows));

  // camera.yaml without K.
  const std::string no_k = base_ + "/no_k";
  fs::copy(view, no_k, fs::copy_options::recursive);
  {
    std::ifstream in(no_k + "/camera.yaml");
    std::string text, line;
    while (std::getline(in, line)) {
      if (line.rfind("K:", 0) != 0) text += line + "\n";
    }
    std::ofstream(no_k + "/camera.yaml") << text;
  }
  refused("--rgbd " + no_k, no_k + "/camera.yaml: K = ");

  // A depth with no finite value anywhere.
  const std::string nan = base_ + "/nan";
  fs::copy(view, nan, fs::copy_options::recursive);
  const cv::Mat depth = io::ReadDepthNpy(view + "/depth.npy");
  io::WriteDepthNpy(nan + "/depth.npy", cv::Mat(depth.size(), CV_32FC1, cv::Scalar(std::nan(""))));
  refused("--rgbd " + nan,
          nan + "/depth.npy: depth = (no return), must hold at least one finite depth > 0");
}

}  // namespace
}  // namespace stowsim
