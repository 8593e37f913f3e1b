// `stowsim calibrate` as a user runs it, on a tiny generated dataset (2
// default episodes with perception, no stored replay, made once per build tree):
//   - --help names every option and the exit codes;
//   - a run writes calibration.md, calibration.json and scenes.csv, prints the
//     verdicts and exits 0 whatever they are; --quiet leaves stderr empty and
//     without it the progress bars go to stderr;
//   - --require-pass exits 3 when a verdict fails or has no data (here the
//     replay verdict has none), and 0 when every verdict passes (a figures file
//     that lists no family of the data has none);
//   - a missing --data, a dataset that is not there, a bad --bootstrap and a
//     malformed figures file exit 2 with one line on stderr, and write nothing.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/dataset.h"
#include "tests/testing/cached_dataset.h"
#include "tests/testing/run_stowsim.h"

namespace stowsim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using Result = testing::StowsimResult;
using testing::ReadBytes;
using testing::RunStowsim;

class CalibrateCliTest : public ::testing::Test {
 protected:
  /// The dataset is shared by the test processes (testing::CachedDataset).
  static void SetUpTestSuite() {
    base_ = new std::string(::testing::TempDir() + "/calibrate_cli_" + std::to_string(getpid()));
    fs::remove_all(*base_);
    fs::create_directories(*base_);
    generator::GenerateOptions o = testing::FamilyOptions("default", 2, 3);
    o.replay = false;
    data_ = new std::string(testing::CachedDataset("calibrate_cli_default", o));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*base_);
    delete base_;
    delete data_;
  }

  static std::string Calibrate(const std::string& out, const std::string& extra = "") {
    return "calibrate --data " + *data_ + " --out " + out + " --bootstrap 50 --threads 2 " + extra;
  }

  /// `text` written to a file of this process; its path.
  static std::string WriteFile(const std::string& name, const std::string& text) {
    const std::string path = *base_ + "/" + name;
    std::ofstream(path) << text;
    return path;
  }

  /// A refused run: exit 2, stderr exactly "error: <message>\n", no output.
  static void ExpectRefused(const std::string& command, const std::string& out,
                            const std::string& message) {
    const Result r = RunStowsim(command);
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_EQ(r.err, "error: " + message + "\n");
    EXPECT_FALSE(fs::exists(out)) << "nothing written for a refused run";
  }

  static std::string* base_;
  static std::string* data_;
};
std::string* CalibrateCliTest::base_ = nullptr;
std::string* CalibrateCliTest::data_ = nullptr;

TEST_F(CalibrateCliTest, HelpNamesEveryOptionAndTheExitCodes) {
  const Result r = RunStowsim("calibrate --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option : {"--data", "--out", "--paper", "--bootstrap", "--seed", "--threads",
                             "--require-pass", "--quiet"}) {
    EXPECT_THAT(r.out, HasSubstr(option));
  }
  EXPECT_THAT(r.out, HasSubstr("config/paper_production.yaml"));
  EXPECT_THAT(r.out, HasSubstr("Exit codes: 0 it ran"));
  EXPECT_THAT(r.out, HasSubstr("3 with\n--require-pass"));
  EXPECT_THAT(RunStowsim("--help").out, HasSubstr("calibrate"));
}

TEST_F(CalibrateCliTest, ARunWritesTheReportAndExits0WhateverTheVerdicts) {
  const std::string out = *base_ + "/report";
  const Result r = RunStowsim(Calibrate(out, "--quiet"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "") << "--quiet";
  EXPECT_THAT(r.out, HasSubstr("default: 2 scenes, held against july_low_clutter"));
  EXPECT_THAT(r.out, HasSubstr("Production C_avg, reconstruction"));
  EXPECT_THAT(r.out, HasSubstr("no data")) << "no stored replay";
  EXPECT_THAT(r.out, HasSubstr("Overall: "));
  EXPECT_THAT(r.out, HasSubstr("report: " + out + "/calibration.md"));
  const nlohmann::json j = nlohmann::json::parse(ReadBytes(out + "/calibration.json"));
  EXPECT_EQ(j["families"][0]["family"], "default");
  EXPECT_EQ(j["families"][0]["scenes"], 2);
  EXPECT_EQ(j["bootstrap"], 50);
  const std::string csv = ReadBytes(out + "/scenes.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3) << "a header and two scenes";
  EXPECT_THAT(ReadBytes(out + "/calibration.md"), HasSubstr("verdicts pass"));
}

TEST_F(CalibrateCliTest, WithoutQuietShowsProgressOnStderr) {
  const Result r = RunStowsim(Calibrate(*base_ + "/progress"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("evaluate " + *data_ + " ["));
  EXPECT_THAT(r.err, HasSubstr("bootstrap default ["));
}

TEST_F(CalibrateCliTest, RequirePassExits3UnlessEveryVerdictPasses) {
  const std::string out = *base_ + "/require";
  const Result failed = RunStowsim(Calibrate(out, "--quiet --require-pass"));
  EXPECT_EQ(failed.exit_code, 3) << failed.err;
  EXPECT_TRUE(fs::exists(out + "/calibration.md")) << "the report is written all the same";
  // A figures file that holds the data's family against nothing: no verdict to fail.
  std::string text = ReadBytes(std::string(STOWSIM_SOURCE_ROOT) + "/config/paper_production.yaml");
  const std::string from = "{family: default,";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "{family: deformed,");
  const std::string paper = WriteFile("no-default.yaml", text);
  const Result passed =
      RunStowsim(Calibrate(*base_ + "/require2", "--quiet --require-pass --paper " + paper));
  EXPECT_EQ(passed.exit_code, 0) << passed.err;
  EXPECT_THAT(passed.out, HasSubstr("default: 2 scenes, no paper row"));
  EXPECT_THAT(passed.out, HasSubstr("Overall: 0 of 0 verdicts pass"));
}

TEST_F(CalibrateCliTest, BadInputExits2WithOneLineAndWritesNothing) {
  const std::string out = *base_ + "/refused";
  const Result missing = RunStowsim("calibrate --out " + out);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.err, HasSubstr("--data is required"));
  EXPECT_FALSE(fs::exists(out));
  ExpectRefused("calibrate --data " + *base_ + "/nothing --out " + out + " --quiet", out,
                *base_ + "/nothing: directory = (missing), must be a dataset directory");
  const Result bootstrap =
      RunStowsim("calibrate --data " + *data_ + " --out " + out + " --bootstrap -1");
  EXPECT_EQ(bootstrap.exit_code, 2);
  EXPECT_FALSE(fs::exists(out));
  std::string text = ReadBytes(std::string(STOWSIM_SOURCE_ROOT) + "/config/paper_production.yaml");
  text.replace(text.find("direct: 78"), 10, "direct: -3");
  const std::string paper = WriteFile("negative.yaml", text);
  ExpectRefused(Calibrate(out, "--quiet --paper " + paper), out,
                paper + ": rows[1].cycles.direct = -3, must be >= 0");
}

}  // namespace
}  // namespace stowsim
