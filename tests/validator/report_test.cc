// The evaluation report (validator/report.h): every file is written, the page
// is self-contained (no external URL, images inline), its tables carry the
// hand-checkable numbers of a tiny synthetic evaluation, and headless Chromium
// renders it (skipped, with a message, where Chromium is not installed).
#include "validator/report.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace stowsim::validator {
namespace {

namespace fs = std::filesystem;

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Two Direct scenes and one Wall scene; method "Good" (K 5) has a valid top-1
/// everywhere (costs 0.2, 0.4, 0.6 -> C_avg 0.40), "Bad" (K 5) violates on
/// scene 0 and is valid only at rank 2 of scene 1 (Cov_1 0, Cov_2 1/3).
Evaluation TinyEvaluation() {
  Evaluation e;
  e.datasets = {"data-test"};
  for (int i = 0; i < 3; ++i) {
    EvaluatedScene s;
    s.episode = i;
    s.family = "default";
    s.strategy = i < 2 ? Strategy::kDirect : Strategy::kWall;
    s.gcu = 0.2 + 0.3 * i;
    e.scenes.push_back(s);
  }
  const auto scene = [](Strategy st, std::vector<RankedCost> top_k) {
    SceneInput in;
    in.strategy = st;
    in.top_k = std::move(top_k);
    in.candidate_tips_B = {Eigen::Vector3d(0.1, 0, 0.05), Eigen::Vector3d(0.1, 0.04, 0.05)};
    in.candidate_valid = {true, false};
    return ComputeSceneMetrics(in);
  };
  EvaluatedMethod good{"Good", 5, 100, "good.h5", {}};
  EvaluatedMethod bad{"Bad", 5, 100, "bad.h5", {}};
  for (int g = 0; g < kNumCostAgainst; ++g) {
    good.scenes[g] = {scene(Strategy::kDirect, {{0.2, false}}),
                      scene(Strategy::kDirect, {{0.4, false}}),
                      scene(Strategy::kWall, {{0.6, false}})};
    bad.scenes[g] = {scene(Strategy::kDirect, {{5.0, true}, {3.0, false}}),
                     scene(Strategy::kDirect, {{2.0, false}, {0.5, false}}),
                     scene(Strategy::kWall, {{1.5, false}})};
  }
  e.methods = {good, bad};
  e.splits = {{"main", "all three scenes", {0, 1, 2}, ""},
              {"challenging", "none", {}, "not available in this test"}};
  GalleryScene gs;
  gs.title = "data-test episode 0";
  gs.rgb = cv::Mat(480, 640, CV_8UC3, cv::Scalar(40, 40, 40));
  gs.X_BC.translation() = Eigen::Vector3d(-0.4, 0, 0.15);
  // Camera looking along +x of B: camera z = B x, camera x = -B y, camera y = -B z.
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  gs.X_BC.linear() = R;
  gs.method = "Good";
  GalleryBlade b;
  b.placement = StraightPlacement(-0.02, 0.0, 0.1, 0.0, 0.2);
  b.cost = {0.2, 0.1};
  b.replay_success = true;
  gs.blades = {b};
  gs.wall_meshes = 0;  // no reconstruction: only the RGB picture
  e.gallery = {gs};
  return e;
}

TEST(ReportTest, WritesSelfContainedPageAndTables) {
  const std::string dir = ::testing::TempDir() + "/report_test";
  fs::remove_all(dir);
  const ReportFiles f = WriteReport(TinyEvaluation(), dir);
  for (const std::string& p :
       {f.index_html, f.tables_md, f.metrics_json, f.main_csv, f.multimodal_csv, f.cov_k_csv}) {
    EXPECT_TRUE(fs::exists(p)) << p;
  }
  const std::string html = Read(f.index_html);
  EXPECT_EQ(html.find("http"), std::string::npos) << "no external URL";
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  EXPECT_NE(html.find("Cov_5"), std::string::npos);
  EXPECT_NE(html.find("not available in this test"), std::string::npos);
  const std::string md = Read(f.tables_md);
  // Good: Direct C_avg (0.2 + 0.4) / 2 = 0.30, All 0.40; Bad: All C_avg 8.5 / 3 = 2.83.
  EXPECT_NE(md.find("| Good | 0.30 | 0.00 (0) | 1.00 |"), std::string::npos) << md;
  EXPECT_NE(md.find("2.83"), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(Read(f.metrics_json));
  const nlohmann::json& bad = j["splits"][0]["results"]["reconstructed"]["Bad"]["All"];
  EXPECT_DOUBLE_EQ(bad["viol"].get<double>(), 1.0 / 3);
  EXPECT_DOUBLE_EQ(bad["cov_k"]["1"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(bad["cov_k"]["2"].get<double>(), 1.0 / 3);
  EXPECT_TRUE(bad["cov_k"]["6"].is_null()) << "beyond the method's K";
  EXPECT_NE(Read(f.cov_k_csv).find("main,true,Bad,2,0.333333"), std::string::npos);
}

TEST(ReportTest, MainTableTextHasEveryMethodAndColumn) {
  const Evaluation e = TinyEvaluation();
  const std::string text = FormatMainTableText(e, 0, CostAgainst::kReconstructed);
  EXPECT_NE(text.find("Direct (2)"), std::string::npos) << text;
  EXPECT_NE(text.find("Wall† (1)"), std::string::npos) << text;
  EXPECT_NE(text.find("Good"), std::string::npos);
  EXPECT_NE(text.find("Bad"), std::string::npos);
  EXPECT_NE(text.find("C_avg"), std::string::npos);
}

TEST(ReportTest, PlateProjectsInFrontOfTheCamera) {
  const Evaluation e = TinyEvaluation();
  std::vector<cv::Point2f> c;
  ASSERT_TRUE(ProjectPlate(e.blade, e.gallery[0].blades[0].placement, e.gallery[0].intrinsics,
                           e.gallery[0].X_BC, &c));
  ASSERT_EQ(c.size(), 8u);
  // The plate is centred on the optical axis's column (y = 0 -> u = cx) and above it (z 0.1 < 0.15
  // is below).
  for (const cv::Point2f& p : c) EXPECT_NEAR(p.x, 319.5, 10.0);
  BladePlacement behind = e.gallery[0].blades[0].placement;
  behind.X_BP.translation().x() = -1.0;
  behind.extension = 0.1;
  EXPECT_FALSE(ProjectPlate(e.blade, behind, e.gallery[0].intrinsics, e.gallery[0].X_BC, &c));
}

TEST(ReportTest, HeadlessChromiumShowsTheTables) {
  if (std::system("command -v chromium > /dev/null 2>&1") != 0) {
    GTEST_SKIP()
        << "chromium is not installed (apt-get install chromium); the browser check is skipped";
  }
  const std::string dir = ::testing::TempDir() + "/report_browser_test";
  fs::remove_all(dir);
  const ReportFiles f = WriteReport(TinyEvaluation(), dir);
  const std::string dom = dir + "/dom.html";
  const std::string cmd =
      "timeout 120 chromium --headless --no-sandbox --disable-gpu --dump-dom file://" +
      fs::absolute(f.index_html).string() + " > " + dom + " 2> " + dir + "/chromium.log";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << Read(dir + "/chromium.log");
  const std::string text = Read(dom);
  EXPECT_NE(text.find("<table>"), std::string::npos);
  EXPECT_NE(text.find("C_avg↓"), std::string::npos);
  EXPECT_NE(text.find("Cov_5↑"), std::string::npos);
  EXPECT_NE(text.find("σ_tip↑"), std::string::npos);
  EXPECT_NE(text.find("Split: main"), std::string::npos);
}

}  // namespace
}  // namespace stowsim::validator
