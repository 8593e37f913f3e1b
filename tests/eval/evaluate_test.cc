// `stowsim evaluate`'s engine (eval/evaluate.h) on a tiny generated
// dataset (4 default-family episodes with perception, made once per run):
//   - the Production row scores the executed critical pose: on true meshes its
//     top-1 cost is the episode's stored production cost;
//   - the Oracle row takes the true affordance set, every line of which is valid
//     on the true meshes, so its top-1 is valid there (Cov_1 = 1 over scenes
//     that have an affordance of their strategy);
//   - a prediction file holding the production poses scores exactly like the
//     Production row;
//   - files that miss episodes, name unknown ones, carry another dataset's hash
//     or the wrong K are refused with the rule in the message; --allow-missing
//     scores missing episodes as failures and says so;
//   - a file may not take a built-in row's name;
//   - datasets of different data versions, or shards of one dataset that
//     disagree, are refused by name unless allow_mixed_versions, which notes
//     the mix first in Evaluation::notes;
//   - with physics replay on, the Oracle's top-1 verdict is that of an
//     independent validator::Replay of the same placement, and replay verdicts
//     supplied by the caller fill the replay columns;
//   - the report of a real evaluation holds its rows and gallery pictures;
//   - each row carries its inputs text and inference time: the built-in rows
//     their fixed texts and no time, a method with files for two datasets the
//     distinct texts joined and the episode-weighted mean of the known times;
//   - results (replay verdicts included) do not depend on the thread count;
//   - a file row with blade occupancy is scored per scene by voxel IoU against
//     the episode's perception blade channel and against the occupancy of the
//     row its `teacher` names (hand-made grids whose IoUs follow from set
//     sizes); a missing episode counts as an empty grid; a student whose
//     teacher was not evaluated has no teacher IoU and the report says so;
//     files of one method that name different teachers are refused, and a
//     dataset whose file has no occupancy has no IoU.
#include "eval/evaluate.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"
#include "core/voxel_grid.h"
#include "eval/report.h"
#include "generator/generate.h"
#include "io/dataset.h"
#include "tests/testing/cached_dataset.h"
#include "tests/testing/data_version.h"
#include "tests/testing/production_predictions.h"
#include "validator/replay.h"
#include "validator/scene_geometry.h"

namespace stowsim::eval {
namespace {

namespace fs = std::filesystem;
using generator::GenerateOptions;
using generator::RunGenerate;
using io::Affordance;
using io::Episode;
using io::EpisodePrediction;
using io::kDatasetSchemaVersion;
using io::ListShards;
using io::PredictionFile;
using io::ReadShard;

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// HTML-escaped as the report escapes (only what a title here can hold).
std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '&' ? std::string("&amp;") : std::string(1, c);
  return out;
}

std::vector<uchar> DecodeBase64(const std::string& s) {
  const std::string chars = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<uchar> out;
  uint32_t acc = 0;
  int bits = 0;
  for (char c : s) {
    if (c == '=') break;
    acc = (acc << 6) | static_cast<uint32_t>(chars.find(c));
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<uchar>((acc >> bits) & 0xFF));
    }
  }
  return out;
}

class EvaluateTest : public ::testing::Test {
 protected:
  /// A dataset of `config` shared by the test processes (testing::CachedDataset),
  /// without physics replay: the challenging split comes from EvaluateOptions.
  static std::string CachedDataset(const std::string& config, int episodes, uint64_t seed) {
    GenerateOptions o = testing::FamilyOptions(config, episodes, seed);
    o.replay = false;
    return testing::CachedDataset("evaluate_test_" + config, o);
  }

  static void SetUpTestSuite() {
    dir_ = new std::string(CachedDataset("default", 4, 5));
    episodes_ = new std::vector<Episode>(ReadShard(ListShards(*dir_).at(0)));
  }
  static void TearDownTestSuite() {
    delete episodes_;
    delete dir_;
  }

  static EvaluateOptions Options() {
    EvaluateOptions o;
    o.data_dirs = {*dir_};
    o.threads = 2;
    o.gallery = 2;
    return o;
  }

  /// A valid file holding each episode's production pose as its only prediction.
  static PredictionFile ProductionFile() {
    return stowsim::testing::ProductionPredictions(*episodes_, "Replayed production", 100);
  }

  static std::string ErrorOf(const EvaluateOptions& o, const PredictionFile& f) {
    try {
      Evaluate(o, {f}, {"preds.h5"});
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }

  static std::string* dir_;
  static std::vector<Episode>* episodes_;
};
std::string* EvaluateTest::dir_ = nullptr;
std::vector<Episode>* EvaluateTest::episodes_ = nullptr;

TEST_F(EvaluateTest, ProductionRowIsTheExecutedPose) {
  const Evaluation e = Evaluate(Options(), {}, {});
  ASSERT_EQ(e.methods.size(), 2u);
  ASSERT_EQ(e.methods[0].name, "Production");
  EXPECT_EQ(e.methods[0].k, 1);
  ASSERT_EQ(e.scenes.size(), episodes_->size());
  for (size_t i = 0; i < episodes_->size(); ++i) {
    const validator::SceneMetrics& m = e.methods[0].scenes[static_cast<int>(CostAgainst::kTrue)][i];
    EXPECT_EQ(m.strategy, (*episodes_)[i].strategy);
    EXPECT_NEAR(m.top1_cost, (*episodes_)[i].production_cost, 1e-9) << "episode " << i;
    EXPECT_EQ(m.num_candidates, 1);
  }
  EXPECT_EQ(e.splits.at(0).name, "main");
  EXPECT_EQ(e.splits[0].scenes.size(), episodes_->size());
  // The challenging split is the episodes whose stored production replay failed,
  // and the Production row carries that verdict.
  ASSERT_EQ(e.splits.at(3).name, "challenging");
  std::vector<int> failed;
  for (size_t i = 0; i < episodes_->size(); ++i) {
    const Episode& ep = (*episodes_)[i];
    const validator::SceneMetrics& m = e.methods[0].scenes[0][i];
    if (!ep.replay) {
      EXPECT_FALSE(m.replay_top1.has_value());
      continue;
    }
    EXPECT_EQ(m.replay_top1, std::optional<bool>(ep.replay->success()));
    if (!ep.replay->success()) failed.push_back(static_cast<int>(i));
  }
  EXPECT_EQ(e.splits[3].scenes, failed);
  if (failed.empty()) {
    EXPECT_FALSE(e.splits[3].note.empty()) << "an empty challenging split says why";
  }
  EXPECT_EQ(e.gallery.size(), 2u);
}

TEST_F(EvaluateTest, OracleTopOneIsValidOnTrueMeshes) {
  const Evaluation e = Evaluate(Options(), {}, {});
  ASSERT_EQ(e.methods[1].name, "Oracle");
  int with_lines = 0;
  for (size_t i = 0; i < episodes_->size(); ++i) {
    const Episode& ep = (*episodes_)[i];
    int lines = 0;
    for (const Affordance& a : ep.affordances) lines += a.strategy == ep.strategy ? 1 : 0;
    const validator::SceneMetrics& m = e.methods[1].scenes[static_cast<int>(CostAgainst::kTrue)][i];
    if (lines == 0) {
      EXPECT_FALSE(m.has_prediction);
      continue;
    }
    ++with_lines;
    EXPECT_EQ(m.first_valid_rank, 1) << "episode " << i << " top-1 cost " << m.top1_cost;
    EXPECT_EQ(m.num_candidates, std::min(lines, 100));
    EXPECT_DOUBLE_EQ(m.valid_fraction, 1.0) << "every affordance line is valid on true meshes";
  }
  ASSERT_GT(with_lines, 0);
  if (with_lines == static_cast<int>(episodes_->size())) {
    const validator::MetricsTable t = TabulateSplit(e, 1, 0, CostAgainst::kTrue);
    EXPECT_DOUBLE_EQ(t.overall.cov_k(1), 1.0);
  }
}

TEST_F(EvaluateTest, FileOfProductionPosesScoresLikeTheProductionRow) {
  const Evaluation e = Evaluate(Options(), {ProductionFile()}, {"preds.h5"});
  ASSERT_EQ(e.methods.size(), 3u);
  EXPECT_EQ(e.methods[2].name, "Replayed production");
  for (int g = 0; g < kNumCostAgainst; ++g) {
    for (size_t i = 0; i < e.scenes.size(); ++i) {
      EXPECT_EQ(e.methods[2].scenes[g][i].top1_cost, e.methods[0].scenes[g][i].top1_cost);
      EXPECT_EQ(e.methods[2].scenes[g][i].top1_violation, e.methods[0].scenes[g][i].top1_violation);
    }
  }
  EXPECT_EQ(e.gallery.at(0).method, "Replayed production");
}

TEST_F(EvaluateTest, MissingEpisodesAreRefusedOrCountedAsFailures) {
  PredictionFile f = ProductionFile();
  f.episodes.erase(f.episodes.begin() + 1);
  const std::string message = ErrorOf(Options(), f);
  EXPECT_NE(message.find("preds.h5: episodes = 1 of 4 episodes missing (1)"), std::string::npos)
      << message;
  EXPECT_NE(message.find("--allow-missing"), std::string::npos) << message;

  EvaluateOptions o = Options();
  o.allow_missing = true;
  const Evaluation e = Evaluate(o, {f}, {"preds.h5"});
  ASSERT_EQ(e.notes.size(), 1u);
  EXPECT_NE(e.notes[0].find("1 of 4 episodes"), std::string::npos) << e.notes[0];
  const validator::MetricsTable t = TabulateSplit(e, 2, 0, CostAgainst::kTrue);
  EXPECT_EQ(t.overall.missing, 1);
  EXPECT_EQ(t.overall.scenes, 4);
  EXPECT_FALSE(e.methods[2].scenes[1][1].covered(5));
}

TEST_F(EvaluateTest, DatasetsOfDifferentDataVersionsAreRefusedOrNoted) {
  const std::string old = ::testing::TempDir() + "/evaluate_test_version_1";
  stowsim::testing::CopyDatasetAsVersion(*dir_, old, std::nullopt);  // as before data_version
  EvaluateOptions o = Options();
  o.data_dirs = {*dir_, old};
  o.oracle = false;
  o.gallery = 0;
  // Refused before the file is matched (its hashes are in both datasets, copies of each other).
  const std::string message = ErrorOf(o, ProductionFile());
  EXPECT_EQ(message, old + ": data_version = 1, differs from " + *dir_ +
                         "'s data_version = " + std::to_string(io::kDataVersion) +
                         " (pass --allow-mixed-versions to mix them)");

  o.allow_mixed_versions = true;
  const Evaluation e = Evaluate(o, {}, {});
  ASSERT_EQ(e.notes.size(), 1u);
  EXPECT_EQ(e.notes[0], "data versions 1 and " + std::to_string(io::kDataVersion) +
                            " mixed (--allow-mixed-versions): " + *dir_ + " data_version " +
                            std::to_string(io::kDataVersion) + "; " + old + " data_version 1");
  EXPECT_EQ(e.scenes.size(), 2 * episodes_->size());
}

TEST_F(EvaluateTest, ShardsOfOneDatasetThatDisagreeAreRefusedByShard) {
  const std::string both = ::testing::TempDir() + "/evaluate_test_two_versions";
  fs::remove_all(both);
  fs::create_directories(both);
  const std::string shard = ListShards(*dir_).at(0);
  const std::string first = both + "/shard-00000-of-00002.h5",
                    second = both + "/shard-00001-of-00002.h5";
  fs::copy_file(shard, first);
  fs::copy_file(shard, second);
  stowsim::testing::SetDataVersion(second, 1);
  EvaluateOptions o = Options();
  o.data_dirs = {both};
  EXPECT_EQ(ErrorOf(o, ProductionFile()),
            second + ": data_version = 1, differs from " + first + "'s data_version = " +
                std::to_string(io::kDataVersion) + " (pass --allow-mixed-versions to mix them)");
}

TEST_F(EvaluateTest, UnknownEpisodeIsRefused) {
  PredictionFile f = ProductionFile();
  f.episodes.push_back(f.episodes.back());
  f.episodes.back().episode = 99;
  f.episodes.back().content_hash.clear();
  const std::string message = ErrorOf(Options(), f);
  EXPECT_NE(message.find("preds.h5: episode 99 = (unknown), dataset"), std::string::npos)
      << message;
}

TEST_F(EvaluateTest, ContentHashOfAnotherDatasetIsRefused) {
  PredictionFile f = ProductionFile();
  f.episodes[2].content_hash = std::string(32, '0');
  const std::string message = ErrorOf(Options(), f);
  EXPECT_NE(message.find(
                "preds.h5: episode 2.content_hash = 00000000000000000000000000000000, must equal"),
            std::string::npos)
      << message;
}

TEST_F(EvaluateTest, WrongKIsRefused) {
  PredictionFile f = ProductionFile();
  f.k = 3;
  const std::string message = ErrorOf(Options(), f);
  EXPECT_NE(message.find("preds.h5: k = 3, must be 5"), std::string::npos) << message;
  EvaluateOptions o = Options();
  o.k = 3;
  EXPECT_NO_THROW(Evaluate(o, {f}, {"preds.h5"}));
}

TEST_F(EvaluateTest, ResultsDoNotDependOnThreads) {
  EvaluateOptions one = Options(), two = Options();
  one.threads = 1;
  two.threads = 2;
  const Evaluation a = Evaluate(one, {ProductionFile()}, {"p"});
  const Evaluation b = Evaluate(two, {ProductionFile()}, {"p"});
  for (size_t m = 0; m < a.methods.size(); ++m) {
    for (int g = 0; g < kNumCostAgainst; ++g) {
      for (size_t i = 0; i < a.scenes.size(); ++i) {
        const validator::SceneMetrics &x = a.methods[m].scenes[g][i],
                                      &y = b.methods[m].scenes[g][i];
        EXPECT_EQ(x.top1_cost, y.top1_cost);
        EXPECT_EQ(x.first_valid_rank, y.first_valid_rank);
        EXPECT_EQ(x.sigma_tip_cm, y.sigma_tip_cm);
        EXPECT_EQ(x.modes, y.modes);
        EXPECT_EQ(x.valid_fraction, y.valid_fraction);
      }
    }
  }
}

TEST_F(EvaluateTest, ReportOfARealEvaluationHoldsItsRowsAndGallery) {
  const Evaluation e = Evaluate(Options(), {ProductionFile()}, {"preds.h5"});
  const std::string out = ::testing::TempDir() + "/evaluate_test_report";
  fs::remove_all(out);
  const ReportFiles f = WriteReport(e, out);
  // metrics.json: every row, and the main split's numbers are TabulateSplit's.
  const nlohmann::json j = nlohmann::json::parse(ReadText(f.metrics_json));
  ASSERT_EQ(j["methods"].size(), 3u);
  EXPECT_EQ(j["methods"][0]["name"], "Production");
  EXPECT_EQ(j["methods"][1]["name"], "Oracle");
  EXPECT_EQ(j["methods"][2]["name"], "Replayed production");
  EXPECT_EQ(j["methods"][2]["source"], "preds.h5");
  EXPECT_EQ(j["scenes"].get<size_t>(), episodes_->size());
  for (int m = 0; m < 3; ++m) {
    for (int g = 0; g < kNumCostAgainst; ++g) {
      const auto against = static_cast<CostAgainst>(g);
      const validator::MetricsTable t = TabulateSplit(e, m, 0, against);
      const nlohmann::json& all =
          j["splits"][0]["results"][Name(against)][e.methods[m].name]["All"];
      EXPECT_EQ(all["scenes"].get<int>(), t.overall.scenes);
      EXPECT_DOUBLE_EQ(all["c_avg"].get<double>(), t.overall.c_avg) << e.methods[m].name;
      EXPECT_EQ(all["violations"].get<int>(), t.overall.violations) << e.methods[m].name;
    }
  }
  // The gallery: one RGB picture per gallery scene, a PNG of the observation's
  // size that differs from the observation (the blades are drawn into it).
  const std::string html = ReadText(f.index_html);
  ASSERT_EQ(e.gallery.size(), 2u);
  const std::string marker = "<img alt=\"RGB view with blades\" src=\"data:image/png;base64,";
  size_t at = 0;
  for (const GalleryScene& g : e.gallery) {
    EXPECT_NE(html.find(Escape(g.title)), std::string::npos) << g.title;
    at = html.find(marker, at);
    ASSERT_NE(at, std::string::npos) << g.title;
    at += marker.size();
    const std::string b64 = html.substr(at, html.find('"', at) - at);
    const cv::Mat png = cv::imdecode(DecodeBase64(b64), cv::IMREAD_COLOR);
    ASSERT_FALSE(png.empty()) << g.title;
    EXPECT_EQ(png.size(), g.rgb.size()) << g.title;
    cv::Mat diff;
    cv::absdiff(png, g.rgb, diff);
    EXPECT_GT(cv::countNonZero(diff.reshape(1)), 0) << g.title << ": no blade drawn";
  }
  EXPECT_EQ(html.find(marker, at), std::string::npos) << "one RGB picture per gallery scene";
}

TEST_F(EvaluateTest, PhysicsReplayOfTheOracleMatchesAnIndependentReplay) {
  const std::string root = STOWSIM_SOURCE_ROOT;
  EvaluateOptions one = Options();
  one.replay_config = validator::LoadReplayConfig(root + "/config/replay.yaml");
  one.threads = 1;
  EvaluateOptions two = one;
  two.threads = 2;
  const Evaluation a = Evaluate(one, {}, {});
  const Evaluation b = Evaluate(two, {}, {});
  ASSERT_EQ(a.methods.at(1).name, "Oracle");
  ASSERT_EQ(a.methods.at(1).kind, RowKind::kOracle);
  const BladeSpec blade = LoadBladeSpec(root + "/assets/blade.urdf");
  int replayed = 0;
  for (size_t i = 0; i < episodes_->size(); ++i) {
    const Episode& ep = (*episodes_)[i];
    // The Oracle's top-1: the lowest-cost affordance line of the episode's
    // strategy (ties by set order).
    int best = -1;
    for (size_t l = 0; l < ep.affordances.size(); ++l) {
      const Affordance& line = ep.affordances[l];
      if (line.strategy != ep.strategy) continue;
      if (best < 0 || line.cost < ep.affordances[best].cost) best = static_cast<int>(l);
    }
    for (int g = 0; g < kNumCostAgainst; ++g) {
      const validator::SceneMetrics& m = a.methods[1].scenes[g][i];
      // Production keeps its stored outcome, which this --no-replay dataset lacks.
      EXPECT_FALSE(a.methods[0].scenes[g][i].replay_top1.has_value()) << "episode " << i;
      if (best < 0) {
        EXPECT_FALSE(m.replay_top1.has_value()) << "episode " << i << ": nothing to replay";
        continue;
      }
      ASSERT_TRUE(m.replay_top1.has_value()) << "episode " << i;
      ASSERT_TRUE(m.replay_best_of_5.has_value()) << "episode " << i;
      EXPECT_TRUE(!*m.replay_top1 || *m.replay_best_of_5)
          << "episode " << i << ": top-1 success is a best-of success";
    }
    if (best < 0) continue;
    ++replayed;
    const Affordance& line = ep.affordances[best];
    const BladePlacement top1 =
        StraightPlacement(kRootX, line.y, line.z, line.roll, line.extension);
    const std::string context = "episode " + std::to_string(ep.index);
    const validator::CostField field(validator::CostGeometryFromScene(ep.scene));
    const bool expected =
        validator::Replay(
            ep.scene, blade,
            validator::ExpandTrajectory(ep.strategy, top1, field, ep.scene.pod, blade, context),
            *one.replay_config, context)
            .success();
    EXPECT_EQ(a.methods[1].scenes[0][i].replay_top1, std::optional<bool>(expected))
        << "episode " << i;
    EXPECT_EQ(a.methods[1].scenes[1][i].replay_top1, std::optional<bool>(expected))
        << "episode " << i;
  }
  ASSERT_GT(replayed, 0);
  // The same verdicts whatever the thread count.
  for (size_t m = 0; m < a.methods.size(); ++m) {
    for (int g = 0; g < kNumCostAgainst; ++g) {
      for (size_t i = 0; i < a.scenes.size(); ++i) {
        EXPECT_EQ(a.methods[m].scenes[g][i].replay_top1, b.methods[m].scenes[g][i].replay_top1);
        EXPECT_EQ(a.methods[m].scenes[g][i].replay_best_of_5,
                  b.methods[m].scenes[g][i].replay_best_of_5);
      }
    }
  }
  // The gallery (the Oracle's blades here) shows the same verdict for rank 1.
  ASSERT_EQ(a.gallery.size(), 2u);
  for (const GalleryScene& g : a.gallery) {
    ASSERT_EQ(g.method, "Oracle");
    size_t scene = 0;
    while (scene < a.scenes.size() &&
           g.title != a.datasets[0] + " episode " + std::to_string(a.scenes[scene].episode)) {
      ++scene;
    }
    ASSERT_LT(scene, a.scenes.size()) << g.title;
    if (g.blades.empty()) continue;
    EXPECT_EQ(g.blades[0].replay_success, a.methods[1].scenes[0][scene].replay_top1) << g.title;
  }
}

TEST_F(EvaluateTest, SuppliedReplayVerdictsFillTheReplayColumns) {
  EvaluateOptions o = Options();
  const uint64_t episode = episodes_->front().index;
  o.replay["Replayed production"][{0, episode}] = ReplayVerdicts{false, true};
  const Evaluation e = Evaluate(o, {ProductionFile()}, {"preds.h5"});
  ASSERT_EQ(e.methods.at(2).kind, RowKind::kFile);
  for (int g = 0; g < kNumCostAgainst; ++g) {
    EXPECT_EQ(e.methods[2].scenes[g][0].replay_top1, std::optional<bool>(false));
    EXPECT_EQ(e.methods[2].scenes[g][0].replay_best_of_5, std::optional<bool>(true));
    for (size_t i = 1; i < e.scenes.size(); ++i) {
      EXPECT_FALSE(e.methods[2].scenes[g][i].replay_top1.has_value()) << "scene " << i;
    }
  }
  const validator::MetricsTable t = TabulateSplit(e, 2, 0, CostAgainst::kReconstructed);
  EXPECT_EQ(t.overall.replay_scenes, 1);
  EXPECT_DOUBLE_EQ(t.overall.replay_top1, 0.0);
  EXPECT_DOUBLE_EQ(t.overall.replay_best_of_5, 1.0);
}

TEST_F(EvaluateTest, AFileNamedLikeABuiltInRowIsRefused) {
  PredictionFile f = ProductionFile();
  f.method = "Oracle";
  EXPECT_EQ(ErrorOf(Options(), f),
            "preds.h5: method = Oracle, is the name of a built-in row; rename it");
}

TEST_F(EvaluateTest, CallerSuppliedChallengingSetOverridesStoredOutcomes) {
  EvaluateOptions o = Options();
  o.challenging = std::set<EpisodeKey>{{0, 2}, {0, 77}};
  const Evaluation e = Evaluate(o, {}, {});
  EXPECT_EQ(e.splits.at(3).scenes, std::vector<int>({2}));
}

TEST_F(EvaluateTest, SeveralDatasetsAreMatchedByHashAndSplitByFamily) {
  const std::string shift = CachedDataset("test_shift", 2, 6);
  EvaluateOptions o = Options();
  o.data_dirs = {*dir_, shift};
  // A file for the default dataset only: matched by its hashes, and the shifted
  // dataset's episodes are missing for that method.
  const std::string message = ErrorOf(o, ProductionFile());
  EXPECT_NE(
      message.find("method Replayed production: dataset " + shift + " = 2 of 2 episodes missing"),
      std::string::npos)
      << message;
  o.allow_missing = true;
  const Evaluation e = Evaluate(o, {ProductionFile()}, {"preds.h5"});
  ASSERT_EQ(e.scenes.size(), 6u);
  EXPECT_EQ(e.splits.at(0).scenes, std::vector<int>({0, 1, 2, 3}));
  EXPECT_EQ(e.splits.at(2).name, "shifted");
  EXPECT_EQ(e.splits.at(2).scenes, std::vector<int>({4, 5}));
  EXPECT_EQ(e.scenes[4].family, "test_shift");
  EXPECT_TRUE(e.methods.at(2).scenes[0][4].missing);
  EXPECT_FALSE(e.methods.at(2).scenes[0][0].missing);
}

TEST_F(EvaluateTest, RowsCarryInputsAndEpisodeWeightedInferenceTime) {
  const std::string shift = CachedDataset("test_shift", 2, 6);
  const std::vector<Episode> shifted = ReadShard(ListShards(shift).at(0));
  EvaluateOptions o = Options();
  o.data_dirs = {*dir_, shift};
  o.gallery = 0;
  // "Two texts": 4 episodes at 10 ms and 2 at 40 ms, inputs that differ.
  // "One text": the same inputs twice, the time known for one file only.
  PredictionFile a = ProductionFile(),
                 b = stowsim::testing::ProductionPredictions(shifted, "Replayed production", 100);
  a.method = b.method = "Two texts";
  a.inputs = "RGB → pose";
  a.inference_ms = 10;
  b.inputs = "point cloud → pose";
  b.inference_ms = 40;
  PredictionFile c = a, d = b;
  c.method = d.method = "One text";
  c.inputs = d.inputs = "6 × 32³ voxels → pose";
  c.inference_ms = std::numeric_limits<double>::quiet_NaN();
  d.inference_ms = 7;
  const Evaluation e = Evaluate(o, {a, b, c, d}, {"a.h5", "b.h5", "c.h5", "d.h5"});
  ASSERT_EQ(e.methods.size(), 4u);
  EXPECT_EQ(e.methods[0].inputs, "executed critical pose (from the dataset)");
  EXPECT_TRUE(std::isnan(e.methods[0].inference_ms));
  EXPECT_EQ(e.methods[1].inputs, "true affordance set (simulator)");
  EXPECT_TRUE(std::isnan(e.methods[1].inference_ms));
  ASSERT_EQ(a.episodes.size(), 4u);
  ASSERT_EQ(b.episodes.size(), 2u);
  EXPECT_EQ(e.methods[2].name, "Two texts");
  EXPECT_EQ(e.methods[2].inputs, "RGB → pose; point cloud → pose");
  EXPECT_DOUBLE_EQ(e.methods[2].inference_ms, (4 * 10.0 + 2 * 40.0) / 6);
  EXPECT_EQ(e.methods[3].name, "One text");
  EXPECT_EQ(e.methods[3].inputs, "6 × 32³ voxels → pose");
  EXPECT_DOUBLE_EQ(e.methods[3].inference_ms, 7.0);
}

TEST_F(EvaluateTest, AFileMatchingSeveralDatasetsOrNoneIsRefused) {
  EvaluateOptions o = Options();
  o.data_dirs = {*dir_, *dir_};
  std::string message = ErrorOf(o, ProductionFile());
  EXPECT_NE(message.find("matches episodes of several --data datasets"), std::string::npos)
      << message;
  PredictionFile f = ProductionFile();
  for (EpisodePrediction& p : f.episodes) p.content_hash.clear();
  message = ErrorOf(o, f);
  EXPECT_NE(message.find("preds.h5: content_hash = (empty in every episode)"), std::string::npos)
      << message;
}

/// Occupied voxel indices of a grid, ascending.
std::vector<int> Occupied(const std::vector<uint8_t>& grid) {
  std::vector<int> out;
  for (int v = 0; v < static_cast<int>(grid.size()); ++v) {
    if (grid[v]) out.push_back(v);
  }
  return out;
}

/// The grids of the occupancy tests, per episode, from the ground truth G (the
/// episode's perception blade channel): the teacher predicts T = G plus two
/// voxels outside G, the student S = G without its first half of voxels. So
/// S ⊂ G ⊂ T and IoU(S, G) = |S| / |G|, IoU(S, T) = |S| / |T|, IoU(T, G) = |G| / |T|.
struct OccupancyCase {
  std::vector<uint8_t> teacher, student;
  int g = 0, s = 0, t = 0;  ///< |G|, |S|, |T|
};

OccupancyCase MakeOccupancyCase(const Episode& ep) {
  OccupancyCase c;
  const std::vector<uint8_t>& gt = ep.perception->blade;
  const std::vector<int> occupied = Occupied(gt);
  c.g = static_cast<int>(occupied.size());
  c.teacher = gt;
  int added = 0;
  for (int v = 0; v < kVoxelCount && added < 2; ++v) {
    if (!gt[v]) {
      c.teacher[v] = 1;
      ++added;
    }
  }
  c.t = c.g + added;
  c.student = gt;
  for (int i = 0; i < c.g / 2; ++i) c.student[occupied[i]] = 0;
  c.s = c.g - c.g / 2;
  return c;
}

TEST_F(EvaluateTest, OccupancyIsScoredAgainstTheBladeChannelAndTheTeacher) {
  PredictionFile teacher = ProductionFile(), student = ProductionFile();
  teacher.method = "Teacher";
  student.method = "Student";
  student.teacher = "Teacher";
  student.inference_ms = 3.5;
  std::vector<OccupancyCase> cases;
  for (size_t i = 0; i < episodes_->size(); ++i) {
    const Episode& ep = (*episodes_)[i];
    ASSERT_TRUE(ep.perception);
    ASSERT_EQ(ep.perception->blade.size(), static_cast<size_t>(kVoxelCount));
    cases.push_back(MakeOccupancyCase(ep));
    ASSERT_GT(cases.back().g, 1) << "episode " << i << ": the blade channel should be occupied";
    teacher.episodes[i].blade_occupancy = cases.back().teacher;
    student.episodes[i].blade_occupancy = cases.back().student;
  }
  EvaluateOptions o = Options();
  o.gallery = 0;
  const Evaluation e = Evaluate(o, {teacher, student}, {"teacher.h5", "student.h5"});
  ASSERT_EQ(e.methods.size(), 4u);
  for (int m = 0; m < 2; ++m) {
    EXPECT_TRUE(e.methods[m].iou_gt.empty()) << e.methods[m].name << ": built-in, no occupancy";
  }
  const EvaluatedMethod &t = e.methods[2], &s = e.methods[3];
  ASSERT_EQ(t.name, "Teacher");
  ASSERT_EQ(s.name, "Student");
  EXPECT_EQ(s.teacher, "Teacher");
  EXPECT_TRUE(t.iou_teacher.empty()) << "the teacher has no teacher";
  ASSERT_EQ(t.iou_gt.size(), e.scenes.size());
  ASSERT_EQ(s.iou_gt.size(), e.scenes.size());
  ASSERT_EQ(s.iou_teacher.size(), e.scenes.size());
  double student_gt = 0, student_teacher = 0;
  for (size_t i = 0; i < cases.size(); ++i) {
    const OccupancyCase& c = cases[i];
    EXPECT_DOUBLE_EQ(s.iou_gt[i], static_cast<double>(c.s) / c.g) << "scene " << i;
    EXPECT_DOUBLE_EQ(s.iou_teacher[i], static_cast<double>(c.s) / c.t) << "scene " << i;
    EXPECT_DOUBLE_EQ(t.iou_gt[i], static_cast<double>(c.g) / c.t) << "scene " << i;
    student_gt += static_cast<double>(c.s) / c.g / cases.size();
    student_teacher += static_cast<double>(c.s) / c.t / cases.size();
  }
  // The report's Distillation table: the split means, and the N_m / σ_tip /
  // Cov_5 of the reconstructed-mesh tables.
  const std::string out = ::testing::TempDir() + "/evaluate_test_distillation";
  fs::remove_all(out);
  const ReportFiles f = WriteReport(e, out);
  const nlohmann::json j = nlohmann::json::parse(ReadText(f.metrics_json));
  ASSERT_TRUE(j.contains("distillation"));
  const nlohmann::json& main = j["distillation"]["splits"].at(0);
  EXPECT_EQ(main["name"], "main");
  ASSERT_EQ(main["rows"].size(), 2u);
  const nlohmann::json& row = main["rows"][1];
  EXPECT_EQ(row["method"], "Student");
  EXPECT_EQ(row["teacher"], "Teacher");
  EXPECT_NEAR(row["iou_gt"].get<double>(), student_gt, 1e-12);
  EXPECT_NEAR(row["iou_teacher"].get<double>(), student_teacher, 1e-12);
  EXPECT_EQ(row["iou_gt_scenes"].get<size_t>(), cases.size());
  EXPECT_EQ(row["inference_ms"].get<double>(), 3.5);
  const validator::MetricsTable mt = TabulateSplit(e, 3, 0, CostAgainst::kReconstructed);
  EXPECT_DOUBLE_EQ(row["n_m"].get<double>(), mt.overall.modes);
  EXPECT_DOUBLE_EQ(row["sigma_tip_cm"].get<double>(), mt.overall.sigma_tip_cm);
  EXPECT_TRUE(main["rows"][0]["iou_teacher"].is_null());
  EXPECT_TRUE(j["distillation"]["notes"].empty());
  const std::string md = ReadText(f.tables_md);
  EXPECT_NE(md.find("## Distillation"), std::string::npos);
  EXPECT_NE(md.find("| Student | Teacher |"), std::string::npos) << md;
}

TEST_F(EvaluateTest, AMissingEpisodeOfAnOccupancyFileCountsAsAnEmptyGrid) {
  PredictionFile f = ProductionFile();
  for (size_t i = 0; i < episodes_->size(); ++i) {
    f.episodes[i].blade_occupancy = (*episodes_)[i].perception->blade;
  }
  f.episodes.erase(f.episodes.begin() + 1);
  EvaluateOptions o = Options();
  o.gallery = 0;
  o.allow_missing = true;
  const Evaluation e = Evaluate(o, {f}, {"preds.h5"});
  const EvaluatedMethod& m = e.methods.at(2);
  ASSERT_EQ(m.iou_gt.size(), episodes_->size());
  for (size_t i = 0; i < episodes_->size(); ++i) {
    // The blade channel is not empty, so an empty grid has IoU 0 with it.
    EXPECT_EQ(m.iou_gt[i], i == 1 ? 0.0 : 1.0) << "scene " << i;
  }
}

TEST_F(EvaluateTest, AStudentWhoseTeacherWasNotEvaluatedHasNoTeacherIoU) {
  PredictionFile student = ProductionFile();
  student.method = "Student";
  student.teacher = "VulcanVoxel";
  for (size_t i = 0; i < episodes_->size(); ++i) {
    student.episodes[i].blade_occupancy = (*episodes_)[i].perception->blade;
  }
  EvaluateOptions o = Options();
  o.gallery = 0;
  const Evaluation e = Evaluate(o, {student}, {"student.h5"});
  const EvaluatedMethod& s = e.methods.at(2);
  EXPECT_EQ(s.iou_gt.size(), episodes_->size());
  EXPECT_TRUE(s.iou_teacher.empty());
  const std::string out = ::testing::TempDir() + "/evaluate_test_no_teacher";
  fs::remove_all(out);
  const ReportFiles f = WriteReport(e, out);
  const std::string note =
      "Student: its teacher VulcanVoxel was not evaluated (no prediction file of method "
      "\"VulcanVoxel\" was given), so IoU vs teacher is —";
  EXPECT_NE(ReadText(f.tables_md).find(note), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(ReadText(f.metrics_json));
  ASSERT_EQ(j["distillation"]["notes"].size(), 1u);
  EXPECT_NE(j["distillation"]["notes"][0].get<std::string>().find(note), std::string::npos);
  EXPECT_TRUE(j["distillation"]["splits"][0]["rows"][0]["iou_teacher"].is_null());
}

TEST_F(EvaluateTest, OccupancyPerDatasetAndOneTeacherPerMethod) {
  const std::string shift = CachedDataset("test_shift", 2, 6);
  const std::vector<Episode> shifted = ReadShard(ListShards(shift).at(0));
  EvaluateOptions o = Options();
  o.data_dirs = {*dir_, shift};
  o.gallery = 0;
  PredictionFile a = ProductionFile(),
                 b = stowsim::testing::ProductionPredictions(shifted, "Student", 100);
  a.method = "Student";
  a.teacher = "VulcanVoxel";
  b.teacher = "RGB FM";
  try {
    Evaluate(o, {a, b}, {"a.h5", "b.h5"});
    ADD_FAILURE() << "two teachers were accepted";
  } catch (const InputError& err) {
    EXPECT_EQ(std::string(err.what()),
              "b.h5: teacher = \"RGB FM\", must agree with the other files of method Student "
              "(a.h5 names \"VulcanVoxel\")");
  }
  // The default dataset's file has occupancy, the shifted one's has none (and
  // names no teacher): IoUs on the main scenes only.
  b.teacher.clear();
  for (size_t i = 0; i < episodes_->size(); ++i) {
    a.episodes[i].blade_occupancy = (*episodes_)[i].perception->blade;
  }
  const Evaluation e = Evaluate(o, {a, b}, {"a.h5", "b.h5"});
  const EvaluatedMethod& s = e.methods.at(2);
  EXPECT_EQ(s.teacher, "VulcanVoxel");
  ASSERT_EQ(s.iou_gt.size(), 6u);
  ASSERT_EQ(e.splits.at(2).name, "shifted");
  const OccupancySummary main = SummarizeOccupancy(e, 2, 0),
                         shift_summary = SummarizeOccupancy(e, 2, 2);
  EXPECT_EQ(main.gt_scenes, 4);
  EXPECT_DOUBLE_EQ(main.iou_gt, 1.0);
  EXPECT_EQ(shift_summary.gt_scenes, 0);
  EXPECT_TRUE(std::isnan(shift_summary.iou_gt));
  for (int i : e.splits[2].scenes) EXPECT_TRUE(std::isnan(s.iou_gt[i])) << "scene " << i;
}

TEST_F(EvaluateTest, BadOptionsAreRefused) {
  EvaluateOptions o = Options();
  o.data_dirs = {::testing::TempDir() + "/no_such_dataset"};
  try {
    Evaluate(o, {}, {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_dataset"), std::string::npos) << e.what();
  }
  o = Options();
  o.data_dirs.clear();
  EXPECT_THROW(Evaluate(o, {}, {}), InputError);
}

}  // namespace
}  // namespace stowsim::eval
