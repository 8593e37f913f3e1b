// `stowsim replay` as a user runs it, on a tiny generated dataset: the
// per-episode CSV and the agreement report it writes, and the one-line errors
// with exit code 2 for a bad prediction file or a missing --episode.
// Prediction files are written raw, the way a third-party writer (h5py) would,
// so that the reader's own validation is what refuses them.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/dataset.h"
#include "tests/testing/raw_predictions.h"
#include "tests/testing/run_stowsim.h"

namespace stowsim {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

using Result = testing::StowsimResult;
using testing::RunStowsim;

std::vector<std::string> ReadLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

/// Splits one CSV line; a field in double quotes may hold commas.
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

/// A fresh directory per test (the tests of this file run in parallel).
std::string TestDir() {
  const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const std::string dir = ::testing::TempDir() + "/replay_cli_" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// Generates `episodes` sparse episodes into DIR/data (no perception, no stored
/// replay: `stowsim replay` needs neither) and returns their dataset indices.
std::vector<uint64_t> Generate(const std::string& dir, int episodes) {
  const std::string sparse = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/sparse.yaml";
  const Result r =
      RunStowsim("generate --config " + sparse + " --episodes " + std::to_string(episodes) +
                 " --seed 4 --out " + dir + "/data --quiet --no-perception --no-replay");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::vector<uint64_t> indices;
  for (const std::string& shard : io::ListShards(dir + "/data")) {
    for (const auto& s : io::ReadShardSummary(shard)) indices.push_back(s.index);
  }
  return indices;
}

constexpr std::array<double, 7> kGoodPose = {-0.02, 0.0, 0.1, 1, 0, 0, 0};

/// A prediction file with K = 1, no candidates and the top-1 pose poses[i]
/// (extension 0.15 m) for episode i.
void WritePredictionFile(const std::string& path, const std::vector<uint64_t>& episodes,
                         const std::vector<std::array<double, 7>>& poses) {
  testing::WriteRawPredictions(path, episodes, poses, 0.15);
}

TEST(ReplayCliTest, WritesOneCsvRowPerEpisodeAndTheAgreementReport) {
  const std::string dir = TestDir();
  const std::vector<uint64_t> indices = Generate(dir, 2);
  ASSERT_EQ(indices.size(), 2u);
  // --out in a directory that does not exist yet: replay creates it.
  const std::string out = dir + "/replays/results.csv";
  const Result r = RunStowsim("replay --data " + dir + "/data --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");

  const std::vector<std::string> lines = ReadLines(out);
  ASSERT_EQ(lines.size(), 1 + indices.size()) << "a header and one row per episode";
  // The columns docs/replay.md lists for --out: static cost, verdict, detail,
  // reach, forces, deflections, item motion.
  const std::vector<std::string> columns = {"episode",
                                            "strategy",
                                            "static_cost",
                                            "static_valid",
                                            "verdict",
                                            "detail",
                                            "reached_extension",
                                            "achieved_extension",
                                            "commanded_extension",
                                            "max_blade_force",
                                            "max_back_deflection",
                                            "max_side_deflection",
                                            "items_ejected",
                                            "items_toppled",
                                            "max_item_displacement",
                                            "steps"};
  EXPECT_EQ(SplitCsv(lines[0]), columns);
  for (size_t i = 0; i < indices.size(); ++i) {
    const std::vector<std::string> row = SplitCsv(lines[1 + i]);
    ASSERT_EQ(row.size(), columns.size()) << lines[1 + i];
    EXPECT_EQ(row[0], std::to_string(indices[i]));
    EXPECT_THAT(row[1], ::testing::AnyOf("Direct", "Corner", "Wall"));
    EXPECT_THAT(row[3], ::testing::AnyOf("0", "1"));
    EXPECT_TRUE(std::isfinite(std::stod(row[2]))) << row[2];
    EXPECT_GT(std::stoi(row[15]), 0) << "steps";
  }

  // The confusion matrix counts every episode once, in the CSV and the JSON.
  const std::vector<std::string> agreement = ReadLines(dir + "/replays/results.agreement.csv");
  ASSERT_EQ(agreement.size(), 17u);  // header, "all" and 3 strategies x 4 cells
  EXPECT_EQ(agreement[0], "strategy,static,replay,count");
  int total = 0, per_strategy = 0;
  for (size_t i = 1; i < agreement.size(); ++i) {
    const std::vector<std::string> row = SplitCsv(agreement[i]);
    (row[0] == "all" ? total : per_strategy) += std::stoi(row[3]);
  }
  EXPECT_EQ(total, 2);
  EXPECT_EQ(per_strategy, 2);
  std::ifstream json_file(dir + "/replays/results.agreement.json");
  const nlohmann::json json = nlohmann::json::parse(json_file);
  EXPECT_EQ(json.at("episodes").get<int>(), 2);
}

TEST(ReplayCliTest, PredictionWithANaNIsOneLineNamingFileAndField) {
  const std::string dir = TestDir();
  const std::vector<uint64_t> indices = Generate(dir, 1);
  ASSERT_EQ(indices.size(), 1u);
  std::array<double, 7> nan_pose = kGoodPose;
  nan_pose[1] = std::numeric_limits<double>::quiet_NaN();
  const std::string pred = dir + "/nan.h5";
  WritePredictionFile(pred, indices, {nan_pose});
  const Result r = RunStowsim("replay --data " + dir + "/data --pred " + pred + " --out " + dir +
                              "/results.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "error: " + pred + ": episode " + std::to_string(indices[0]) +
                       " top_k[0].pose[1] = nan, must be finite\n");
  EXPECT_FALSE(fs::exists(dir + "/results.csv")) << "nothing may be written on bad input";
}

TEST(ReplayCliTest, PredictionForAnUnknownEpisodeIsOneLineNamingFileAndEpisode) {
  const std::string dir = TestDir();
  const std::vector<uint64_t> indices = Generate(dir, 1);
  ASSERT_EQ(indices.size(), 1u);
  const uint64_t unknown = indices[0] + 1000;
  const std::string pred = dir + "/unknown.h5";
  WritePredictionFile(pred, {indices[0], unknown}, {kGoodPose, kGoodPose});
  const Result r = RunStowsim("replay --data " + dir + "/data --pred " + pred + " --out " + dir +
                              "/results.csv");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("error: " + pred + ": "));
  EXPECT_THAT(r.err, HasSubstr("episode " + std::to_string(unknown)));
  EXPECT_FALSE(fs::exists(dir + "/results.csv")) << "nothing may be written on bad input";
}

TEST(ReplayCliTest, PredictionMissingAnEpisodeIsOneLineNamingFileAndEpisode) {
  const std::string dir = TestDir();
  const std::vector<uint64_t> indices = Generate(dir, 2);
  ASSERT_EQ(indices.size(), 2u);
  const std::string pred = dir + "/missing.h5";
  WritePredictionFile(pred, {indices[1]}, {kGoodPose});
  const Result r = RunStowsim("replay --data " + dir + "/data --pred " + pred);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "error: " + pred + ": episode " + std::to_string(indices[0]) +
                       " = (missing), the prediction file has no top-1 placement for this "
                       "episode\n");
}

TEST(ReplayCliTest, EpisodeNotInTheDatasetIsExitCode2) {
  const std::string dir = TestDir();
  const std::vector<uint64_t> indices = Generate(dir, 1);
  ASSERT_EQ(indices.size(), 1u);
  const uint64_t missing = indices[0] + 1000;
  const Result r = RunStowsim("replay --data " + dir + "/data --episode " +
                              std::to_string(missing) + " --out " + dir + "/results.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "error: " + dir + "/data: --episode = " + std::to_string(missing) +
                       ", no such episode in the dataset's complete shards\n");
  EXPECT_FALSE(fs::exists(dir + "/results.csv"));
}

TEST(ReplayCliTest, OracleReplaysTrueLinesWithoutAPredictionFileAndIsThreadIndependent) {
  const std::string dir = TestDir();
  const std::vector<uint64_t> indices = Generate(dir, 3);
  ASSERT_EQ(indices.size(), 3u);
  const std::string data = " --data " + dir + "/data";
  const Result best = RunStowsim("replay" + data + " --oracle best --out " + dir + "/best.csv");
  ASSERT_EQ(best.exit_code, 0) << best.err;
  EXPECT_THAT(best.out, HasSubstr("the best true line per episode"));
  // Each episode is replayed or skipped with a reason (no line of its strategy).
  const std::vector<std::string> rows = ReadLines(dir + "/best.csv");
  ASSERT_GE(rows.size(), 2u);
  size_t skipped = 0;
  for (size_t pos = 0; (pos = best.out.find("skipped: no true", pos)) != std::string::npos; ++pos)
    ++skipped;
  EXPECT_EQ(rows.size() - 1 + skipped, indices.size());
  // The Oracle's top-1 line is valid on the true meshes: C_total < 1.
  for (size_t i = 1; i < rows.size(); ++i) EXPECT_EQ(SplitCsv(rows[i])[3], "1") << rows[i];

  const Result one =
      RunStowsim("replay" + data + " --oracle random --threads 1 --out " + dir + "/r1.csv");
  const Result two =
      RunStowsim("replay" + data + " --oracle random --threads 2 --out " + dir + "/r2.csv");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(ReadLines(dir + "/r1.csv"), ReadLines(dir + "/r2.csv"));
  // The same stdout up to the line naming the files written.
  EXPECT_EQ(one.out.substr(0, one.out.find("wrote ")), two.out.substr(0, two.out.find("wrote ")));
}

/// Pixels of the blade's red (generator/replay_frames.h draws it pure red).
int RedPixels(const cv::Mat& bgr) {
  int n = 0;
  for (int r = 0; r < bgr.rows; ++r) {
    for (int c = 0; c < bgr.cols; ++c) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(r, c);
      n += p[2] > 150 && p[1] < 60 && p[0] < 60;
    }
  }
  return n;
}

TEST(ReplayCliTest, FramesShowTheBladeInTheEpisodesView) {
  const std::string dir = TestDir();
  const std::vector<uint64_t> indices = Generate(dir, 1);
  ASSERT_EQ(indices.size(), 1u);
  const Result r = RunStowsim("replay --data " + dir + "/data --episode " +
                              std::to_string(indices[0]) + " --frames " + dir + "/frames");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::Episode ep = io::ReadShard(io::ListShards(dir + "/data")[0])[0];
  // frame_00000.png, frame_00001.png, ... with no gap, each the camera's size.
  int frames = 0, most_red = 0;
  for (;; ++frames) {
    char name[32];
    std::snprintf(name, sizeof name, "/frames/frame_%05d.png", frames);
    if (!fs::exists(dir + name)) break;
    const cv::Mat frame = cv::imread(dir + name, cv::IMREAD_COLOR);
    ASSERT_EQ(frame.cols, ep.rgb.cols);
    ASSERT_EQ(frame.rows, ep.rgb.rows);
    most_red = std::max(most_red, RedPixels(frame));
  }
  EXPECT_GE(frames, 2);
  EXPECT_GT(fs::file_size(dir + "/frames/replay.avi"), 0u);
  // The blade, drawn red, shows in the frames and not in the stored view.
  EXPECT_GT(most_red, RedPixels(ep.rgb) + 50);
}

TEST(ReplayCliTest, OracleAndPredAreExclusive) {
  const std::string dir = TestDir();
  const Result r = RunStowsim("replay --data " + dir + " --oracle best --pred x.h5");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("excludes"));
}

}  // namespace
}  // namespace stowsim
