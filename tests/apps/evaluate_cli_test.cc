// `stowsim evaluate` as a user runs it, on a tiny generated dataset (2 sparse
// episodes with perception, no stored replay, made once per build tree):
//   - a good prediction file gives exit code 0, the six report files and the
//     main table on stdout, with the file's method as a row of metrics.json;
//   - a refused prediction file (wrong k, unknown episode) gives exit code 2,
//     exactly one line on stderr naming the file and the field, and no report
//     directory at all;
//   - two datasets of different data versions give exit code 2 and one line
//     naming both, unless --allow-mixed-versions, which notes the mix.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/dataset.h"
#include "io/predictions.h"
#include "tests/testing/cached_dataset.h"
#include "tests/testing/data_version.h"
#include "tests/testing/production_predictions.h"
#include "tests/testing/run_stowsim.h"

namespace stowsim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using Result = testing::StowsimResult;
using testing::RunStowsim;

class EvaluateCliTest : public ::testing::Test {
 protected:
  /// The dataset is shared by the test processes (testing::CachedDataset).
  /// Prediction files and reports go to a directory of this process.
  static void SetUpTestSuite() {
    base_ = new std::string(::testing::TempDir() + "/evaluate_cli_" + std::to_string(getpid()));
    fs::remove_all(*base_);
    fs::create_directories(*base_);
    generator::GenerateOptions o = testing::FamilyOptions("sparse", 2, 3);
    o.replay = false;
    data_ = new std::string(testing::CachedDataset("evaluate_cli_sparse", o));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*base_);
    delete base_;
    delete data_;
  }

  static std::string Data() { return *data_; }

  /// A file with each episode's production pose as its only prediction.
  static io::PredictionFile ProductionFile() {
    return testing::ProductionPredictions(io::ReadShard(io::ListShards(Data()).at(0)),
                                          "File production", 1);
  }

  static std::string Write(const io::PredictionFile& f, const std::string& name) {
    const std::string path = *base_ + "/" + name;
    io::WritePredictions(path, f);
    return path;
  }

  static std::string Evaluate(const std::string& pred, const std::string& out) {
    return "evaluate --data " + Data() + " --pred " + pred + " --out " + out +
           " --no-replay --quiet --threads 2 --gallery 1";
  }

  /// A refused file: exit 2, stderr exactly "error: <message>\n", no report.
  static void ExpectRefused(const std::string& pred, const std::string& message) {
    const std::string out = *base_ + "/refused-report";
    fs::remove_all(out);
    const Result r = RunStowsim(Evaluate(pred, out));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err.substr(0, r.err.find('\n') + 1), "error: " + pred + ": " + message + "\n");
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
    EXPECT_FALSE(fs::exists(out)) << "nothing written for a refused file";
  }

  static std::string* base_;
  static std::string* data_;
};
std::string* EvaluateCliTest::base_ = nullptr;
std::string* EvaluateCliTest::data_ = nullptr;

TEST_F(EvaluateCliTest, GoodRunWritesTheReportAndPrintsTheMainTable) {
  const std::string pred = Write(ProductionFile(), "good.h5");
  const std::string out = *base_ + "/report";
  const Result r = RunStowsim(Evaluate(pred, out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "") << "--quiet";
  EXPECT_THAT(r.out,
              HasSubstr("Main split (2 scenes), C_total (cm) against reconstructed meshes:"));
  EXPECT_THAT(r.out, HasSubstr("Against true meshes:"));
  EXPECT_THAT(r.out, HasSubstr("File production"));
  EXPECT_THAT(r.out, HasSubstr("report: " + out + "/index.html"));
  for (const char* file :
       {"index.html", "tables.md", "metrics.json", "main.csv", "multimodal.csv", "cov_k.csv"}) {
    EXPECT_TRUE(fs::exists(out + "/" + file)) << file;
  }
  const nlohmann::json j = nlohmann::json::parse(testing::ReadBytes(out + "/metrics.json"));
  ASSERT_EQ(j["methods"].size(), 3u);
  EXPECT_EQ(j["methods"][0]["name"], "Production");
  EXPECT_EQ(j["methods"][1]["name"], "Oracle");
  EXPECT_EQ(j["methods"][2]["name"], "File production");
  EXPECT_EQ(j["methods"][2]["source"], pred);
  EXPECT_EQ(j["scenes"].get<int>(), 2);
  // The file holds the production poses: it scores like the Production row.
  const nlohmann::json& results = j["splits"][0]["results"]["true"];
  EXPECT_EQ(results["File production"]["All"]["c_avg"], results["Production"]["All"]["c_avg"]);
  EXPECT_EQ(results["File production"]["All"]["violations"],
            results["Production"]["All"]["violations"]);
}

TEST_F(EvaluateCliTest, WithoutQuietShowsOneProgressBarPerDataset) {
  const std::string pred = Write(ProductionFile(), "progress.h5");
  std::string command = Evaluate(pred, *base_ + "/progress-report");
  command.erase(command.find(" --quiet"), std::string(" --quiet").size());
  const Result r = RunStowsim(command);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // stderr is not a terminal here: the bar prints a line per tenth and at the end.
  EXPECT_THAT(r.err, ::testing::StartsWith("evaluate " + Data() + " ["));
  EXPECT_THAT(r.err, HasSubstr("] 2/2 episodes"));
}

TEST_F(EvaluateCliTest, TwoFilesOfOneMethodAreTwoRowsUnderTheirLabels) {
  const std::string a = Write(ProductionFile(), "first.h5"),
                    b = Write(ProductionFile(), "second.h5");
  const std::string out = *base_ + "/labelled";
  const std::string both = "evaluate --data " + Data() + " --out " + out +
                           " --no-replay --quiet --threads 2 --gallery 0";
  // Without labels: one method, two files for one dataset.
  const Result refused = RunStowsim(both + " --pred " + a + " --pred " + b);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_EQ(refused.err, "error: " + b +
                             ": method = File production, a second file of this "
                             "method for " +
                             Data() + " (first: " + a +
                             "); give each model its own row with --pred LABEL=FILE or `stowsim "
                             "predict --name LABEL`\n");
  const Result r = RunStowsim(both + " --pred 'model A=" + a + "' --pred 'model B=" + b + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(testing::ReadBytes(out + "/metrics.json"));
  ASSERT_EQ(j["methods"].size(), 4u);
  EXPECT_EQ(j["methods"][2]["name"], "model A");
  EXPECT_EQ(j["methods"][2]["source"], a);
  EXPECT_EQ(j["methods"][3]["name"], "model B");
  const nlohmann::json& results = j["splits"][0]["results"]["reconstructed"];
  EXPECT_EQ(results["model A"]["All"]["c_avg"], results["model B"]["All"]["c_avg"]);
  // A label needs a name and a file.
  const Result bad = RunStowsim(both + " --pred =" + a);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err, "error: command line: --pred = =" + a +
                         ", must be FILE or LABEL=FILE with a non-empty label and file\n");
}

TEST_F(EvaluateCliTest, WrongKIsRefusedWithOneLine) {
  io::PredictionFile f = ProductionFile();
  f.k = 3;
  const std::string pred = Write(f, "k3.h5");
  ExpectRefused(pred, "k = 3, must be 5, the K this evaluation asks for (--k)");
}

TEST_F(EvaluateCliTest, UnknownEpisodeIsRefusedWithOneLine) {
  io::PredictionFile f = ProductionFile();
  f.episodes.push_back(f.episodes.back());
  f.episodes.back().episode = 99;
  f.episodes.back().content_hash.clear();
  const std::string pred = Write(f, "unknown.h5");
  ExpectRefused(pred, "episode 99 = (unknown), dataset " + Data() +
                          " has no such episode (it has 2 episodes)");
}

TEST_F(EvaluateCliTest, MixedDataVersionsAreRefusedWithOneLineUnlessAllowed) {
  const std::string old = *base_ + "/old-data";
  testing::CopyDatasetAsVersion(Data(), old, 1);
  const std::string out = *base_ + "/mixed-report";
  const std::string command = "evaluate --data " + Data() + " --data " + old + " --out " + out +
                              " --no-replay --quiet --threads 2 --gallery 0";
  const Result refused = RunStowsim(command);
  EXPECT_EQ(refused.exit_code, 2);
  const std::string version = std::to_string(io::kDataVersion);
  EXPECT_EQ(refused.err, "error: " + old + ": data_version = 1, differs from " + Data() +
                             "'s data_version = " + version +
                             " (pass --allow-mixed-versions to mix them)\n");
  EXPECT_FALSE(fs::exists(out)) << "nothing written on refusal";

  const Result mixed = RunStowsim(command + " --allow-mixed-versions");
  ASSERT_EQ(mixed.exit_code, 0) << mixed.err;
  const std::string note = "data versions 1 and " + version +
                           " mixed (--allow-mixed-versions): " + Data() + " data_version " +
                           version + "; " + old + " data_version 1";
  EXPECT_THAT(mixed.out, HasSubstr("note: " + note + "\n"));
  const nlohmann::json j = nlohmann::json::parse(testing::ReadBytes(out + "/metrics.json"));
  ASSERT_FALSE(j["notes"].empty());
  EXPECT_EQ(j["notes"][0], note);
}

}  // namespace
}  // namespace stowsim
