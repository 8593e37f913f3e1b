// The evaluation report (eval/report.h): every file is written, the page
// is self-contained (no external URL, images inline), its tables carry the
// hand-checkable numbers of a tiny synthetic evaluation, metrics.json and the
// CSV files hold exactly TabulateSplit's numbers for every split, mesh set,
// method and strategy (a method with K < 5, missing scenes and replay verdicts
// included), the Methods table comes first with each row's inputs and
// inference time ("—" / null where unknown), and headless Chromium renders it (skipped, with a
// message, where Chromium is not installed). VoxelIoU is |A ∩ B| / |A ∪ B| on hand-made grids
// (1 for two empty ones); the Distillation table appears only when some row has blade
// occupancy, one line per such row on main and shifted, with the means of the per-scene IoUs
// over the scenes that have one, the student's teacher, and the reconstructed-mesh N_m, σ_tip
// and Cov_5 of TabulateSplit; a teacher that was not evaluated gets a footnote.
#include "eval/report.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/voxel_grid.h"
namespace stowsim::eval {
namespace {

namespace fs = std::filesystem;
using validator::ComputeSceneMetrics;
using validator::kMaxCoverageK;
using validator::kNumStrategies;
using validator::MetricsSummary;
using validator::MetricsTable;
using validator::RankedCost;
using validator::SceneInput;
using validator::Strategy;

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A file row with no scenes yet (inputs and inference time unknown).
EvaluatedMethod Row(const std::string& name, int k, int candidates, const std::string& source) {
  EvaluatedMethod m;
  m.name = name;
  m.k = k;
  m.candidates = candidates;
  m.source = source;
  return m;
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
  EvaluatedMethod good = Row("Good", 5, 100, "good.h5");
  EvaluatedMethod bad = Row("Bad", 5, 100, "bad.h5");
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

/// TinyEvaluation plus "Short" (K 3, no candidates): scene 0 missing, scene 1
/// valid at rank 1 with replay verdicts (top-1 failed, best-of-5 succeeded),
/// scene 2 invalid; and a split with only the Wall scene.
Evaluation EvaluationWithShortMethod() {
  Evaluation e = TinyEvaluation();
  EvaluatedMethod short_k = Row("Short", 3, 0, "short.h5");
  for (int g = 0; g < kNumCostAgainst; ++g) {
    SceneInput missing;
    missing.missing = true;
    SceneInput valid;
    valid.top_k = {{0.3 + g, false}};
    valid.replay_top1 = false;
    valid.replay_best_of_5 = true;
    SceneInput invalid;
    invalid.strategy = Strategy::kWall;
    invalid.top_k = {{2.5, false}, {1.5, true}};
    short_k.scenes[g] = {ComputeSceneMetrics(missing), ComputeSceneMetrics(valid),
                         ComputeSceneMetrics(invalid)};
  }
  e.methods.push_back(short_k);
  e.splits.insert(e.splits.begin() + 1, Split{"wall_only", "the Wall scene", {2}, ""});
  return e;
}

std::vector<std::string> SplitOn(const std::string& s, char sep) {
  std::vector<std::string> out(1);
  for (char c : s) {
    if (c == sep) {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

/// The rows of a CSV file without its header (asserted to be `header`).
std::vector<std::vector<std::string>> CsvRows(const std::string& path, const std::string& header) {
  std::vector<std::string> lines = SplitOn(Read(path), '\n');
  EXPECT_EQ(lines.front(), header) << path;
  EXPECT_EQ(lines.back(), "") << path << " ends with a newline";
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 1; i + 1 < lines.size(); ++i) rows.push_back(SplitOn(lines[i], ','));
  return rows;
}

/// A JSON number or null is `v` (null for NaN).
void ExpectJsonNumber(const nlohmann::json& j, double v, const std::string& what) {
  if (!std::isfinite(v)) {
    EXPECT_TRUE(j.is_null()) << what << " = " << j;
  } else {
    ASSERT_TRUE(j.is_number()) << what << " = " << j;
    EXPECT_DOUBLE_EQ(j.get<double>(), v) << what;
  }
}

/// A CSV cell is `v` to its 6 printed decimals (empty for NaN).
void ExpectCsvNumber(const std::string& cell, double v, const std::string& what) {
  if (!std::isfinite(v)) {
    EXPECT_EQ(cell, "") << what;
  } else {
    ASSERT_FALSE(cell.empty()) << what;
    EXPECT_NEAR(std::stod(cell), v, 5e-7) << what;
  }
}

const char* const kColumns[kNumStrategies + 1] = {"Direct", "Corner", "Wall", "All"};

const MetricsSummary& ColumnOf(const MetricsTable& t, int c) {
  return c < kNumStrategies ? t.by_strategy[c] : t.overall;
}

TEST(ReportTest, MetricsJsonHoldsTabulateSplitOfEveryCell) {
  const Evaluation e = EvaluationWithShortMethod();
  const std::string dir = ::testing::TempDir() + "/report_json_test";
  fs::remove_all(dir);
  const nlohmann::json j = nlohmann::json::parse(Read(WriteReport(e, dir).metrics_json));
  EXPECT_EQ(j["datasets"], nlohmann::json(e.datasets));
  EXPECT_EQ(j["scenes"].get<size_t>(), e.scenes.size());
  ASSERT_EQ(j["methods"].size(), e.methods.size());
  for (size_t m = 0; m < e.methods.size(); ++m) {
    EXPECT_EQ(j["methods"][m]["name"], e.methods[m].name);
    EXPECT_EQ(j["methods"][m]["k"].get<int>(), e.methods[m].k);
    EXPECT_EQ(j["methods"][m]["candidates"].get<int>(), e.methods[m].candidates);
    EXPECT_EQ(j["methods"][m]["source"], e.methods[m].source);
  }
  ASSERT_EQ(j["splits"].size(), e.splits.size());
  for (size_t s = 0; s < e.splits.size(); ++s) {
    const nlohmann::json& js = j["splits"][s];
    EXPECT_EQ(js["name"], e.splits[s].name);
    EXPECT_EQ(js["scenes"].get<size_t>(), e.splits[s].scenes.size());
    EXPECT_EQ(js["note"], e.splits[s].note);
    for (int g = 0; g < kNumCostAgainst; ++g) {
      const auto against = static_cast<CostAgainst>(g);
      for (size_t m = 0; m < e.methods.size(); ++m) {
        const MetricsTable t = TabulateSplit(e, static_cast<int>(m), static_cast<int>(s), against);
        for (int c = 0; c <= kNumStrategies; ++c) {
          const std::string what =
              e.splits[s].name + "/" + Name(against) + "/" + e.methods[m].name + "/" + kColumns[c];
          const nlohmann::json& cell = js["results"][Name(against)][e.methods[m].name][kColumns[c]];
          ASSERT_TRUE(cell.is_object()) << what;
          const MetricsSummary& sum = ColumnOf(t, c);
          EXPECT_EQ(cell["scenes"].get<int>(), sum.scenes) << what;
          EXPECT_EQ(cell["missing"].get<int>(), sum.missing) << what;
          EXPECT_EQ(cell["scored"].get<int>(), sum.scored) << what;
          EXPECT_EQ(cell["violations"].get<int>(), sum.violations) << what;
          EXPECT_EQ(cell["multimodal_scenes"].get<int>(), sum.multimodal_scenes) << what;
          EXPECT_EQ(cell["replay_scenes"].get<int>(), sum.replay_scenes) << what;
          ExpectJsonNumber(cell["c_avg"], sum.c_avg, what + " c_avg");
          ExpectJsonNumber(cell["viol"], sum.viol, what + " viol");
          ExpectJsonNumber(cell["sigma_tip_cm"], sum.sigma_tip_cm, what + " sigma_tip_cm");
          ExpectJsonNumber(cell["n_m"], sum.modes, what + " n_m");
          ExpectJsonNumber(cell["valid_fraction"], sum.valid_fraction, what + " valid_fraction");
          ExpectJsonNumber(cell["replay_top1"], sum.replay_top1, what + " replay_top1");
          ExpectJsonNumber(cell["replay_best_of_5"], sum.replay_best_of_5,
                           what + " replay_best_of_5");
          ASSERT_EQ(cell["cov_k"].size(), static_cast<size_t>(kMaxCoverageK)) << what;
          for (int k = 1; k <= kMaxCoverageK; ++k) {
            const nlohmann::json& cov = cell["cov_k"][std::to_string(k)];
            if (k > e.methods[m].k) {
              EXPECT_TRUE(cov.is_null()) << what << " Cov_" << k << " is beyond the method's K";
            } else {
              ExpectJsonNumber(cov, sum.cov_k(k), what + " Cov_" + std::to_string(k));
            }
          }
        }
      }
    }
  }
  // Hand-checked cells of "Short" on main against reconstructed meshes: 3
  // scenes, 1 missing, 2 scored (0.3 and 2.5 -> C_avg 1.4), violations: the
  // missing scene (its top-1 counts as violating), Cov_1 = 1/3, one replayed
  // scene (top-1 failed, best-of-5 succeeded).
  const nlohmann::json& all = j["splits"][0]["results"]["reconstructed"]["Short"]["All"];
  EXPECT_EQ(all["scenes"].get<int>(), 3);
  EXPECT_EQ(all["missing"].get<int>(), 1);
  EXPECT_EQ(all["scored"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(all["c_avg"].get<double>(), 1.4);
  EXPECT_DOUBLE_EQ(all["cov_k"]["1"].get<double>(), 1.0 / 3);
  EXPECT_TRUE(all["cov_k"]["4"].is_null());
  EXPECT_EQ(all["replay_scenes"].get<int>(), 1);
  EXPECT_DOUBLE_EQ(all["replay_top1"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(all["replay_best_of_5"].get<double>(), 1.0);
}

/// An interval's two CSV cells are `i` (empty for none).
void ExpectCsvInterval(const std::vector<std::string>& row, size_t at, const Interval& i,
                       const std::string& what) {
  ExpectCsvNumber(row.at(at), i.low, what + " low");
  ExpectCsvNumber(row.at(at + 1), i.high, what + " high");
}

TEST(ReportTest, CsvFilesHoldTabulateSplitOfEveryCell) {
  Evaluation e = EvaluationWithShortMethod();
  AddBootstrapIntervals(&e, 200, 7, 2);
  const std::string dir = ::testing::TempDir() + "/report_csv_test";
  fs::remove_all(dir);
  const ReportFiles f = WriteReport(e, dir);
  const auto main_rows =
      CsvRows(f.main_csv,
              "split,against,method,strategy,scenes,missing,scored,c_avg,"
              "violations,viol,cov_5,replay_scenes,replay_top1,replay_best_of_5,c_avg_lo,"
              "c_avg_hi,viol_lo,viol_hi,cov_5_lo,cov_5_hi,replay_top1_lo,replay_top1_hi,"
              "replay_best_of_5_lo,replay_best_of_5_hi");
  const auto mm_rows = CsvRows(f.multimodal_csv,
                               "split,against,method,strategy,multimodal_scenes,sigma_tip_cm,n_m,"
                               "valid_fraction,sigma_tip_cm_lo,sigma_tip_cm_hi,n_m_lo,n_m_hi,"
                               "valid_fraction_lo,valid_fraction_hi");
  const auto cov_rows = CsvRows(f.cov_k_csv, "split,against,method,k,cov,cov_lo,cov_hi");
  // One row per split, mesh set, method and column, in that order.
  ASSERT_EQ(main_rows.size(), e.splits.size() * kNumCostAgainst * e.methods.size() * 4);
  ASSERT_EQ(mm_rows.size(), main_rows.size());
  size_t row = 0, cov_row = 0;
  for (size_t s = 0; s < e.splits.size(); ++s) {
    for (int g = 0; g < kNumCostAgainst; ++g) {
      const auto against = static_cast<CostAgainst>(g);
      for (size_t m = 0; m < e.methods.size(); ++m) {
        const MetricsTable t = TabulateSplit(e, static_cast<int>(m), static_cast<int>(s), against);
        for (int c = 0; c <= kNumStrategies; ++c, ++row) {
          const std::vector<std::string> key = {e.splits[s].name, Name(against), e.methods[m].name,
                                                kColumns[c]};
          const std::string what = key[0] + "/" + key[1] + "/" + key[2] + "/" + key[3];
          const std::vector<std::string>& r = main_rows[row];
          ASSERT_EQ(r.size(), 24u) << what;
          EXPECT_EQ(std::vector<std::string>(r.begin(), r.begin() + 4), key);
          const MetricsSummary& sum = ColumnOf(t, c);
          EXPECT_EQ(r[4], std::to_string(sum.scenes)) << what;
          EXPECT_EQ(r[5], std::to_string(sum.missing)) << what;
          EXPECT_EQ(r[6], std::to_string(sum.scored)) << what;
          ExpectCsvNumber(r[7], sum.c_avg, what + " c_avg");
          EXPECT_EQ(r[8], std::to_string(sum.violations)) << what;
          ExpectCsvNumber(r[9], sum.viol, what + " viol");
          if (e.methods[m].k < 5) {
            EXPECT_EQ(r[10], "") << what << ": no Cov_5 for a method with K < 5";
          } else {
            ExpectCsvNumber(r[10], sum.cov_k(5), what + " cov_5");
          }
          EXPECT_EQ(r[11], std::to_string(sum.replay_scenes)) << what;
          ExpectCsvNumber(r[12], sum.replay_top1, what + " replay_top1");
          ExpectCsvNumber(r[13], sum.replay_best_of_5, what + " replay_best_of_5");
          const TableIntervals& ti =
              *IntervalsOf(e, static_cast<int>(m), static_cast<int>(s), against);
          const SummaryIntervals& iv = c < kNumStrategies ? ti.by_strategy[c] : ti.overall;
          ExpectCsvInterval(r, 14, iv.c_avg, what + " c_avg");
          ExpectCsvInterval(r, 16, iv.viol, what + " viol");
          ExpectCsvInterval(r, 18, e.methods[m].k < 5 ? Interval{} : iv.cov[4], what + " cov_5");
          ExpectCsvInterval(r, 20, iv.replay_top1, what + " replay_top1");
          ExpectCsvInterval(r, 22, iv.replay_best_of_5, what + " replay_best_of_5");

          const std::vector<std::string>& q = mm_rows[row];
          ASSERT_EQ(q.size(), 14u) << what;
          EXPECT_EQ(std::vector<std::string>(q.begin(), q.begin() + 4), key);
          EXPECT_EQ(q[4], std::to_string(sum.multimodal_scenes)) << what;
          ExpectCsvNumber(q[5], sum.sigma_tip_cm, what + " sigma_tip_cm");
          ExpectCsvNumber(q[6], sum.modes, what + " n_m");
          ExpectCsvNumber(q[7], sum.valid_fraction, what + " valid_fraction");
          ExpectCsvInterval(q, 8, iv.sigma_tip_cm, what + " sigma_tip_cm");
          ExpectCsvInterval(q, 10, iv.modes, what + " n_m");
          ExpectCsvInterval(q, 12, iv.valid_fraction, what + " valid_fraction");
        }
        // cov_k.csv: K = 1 .. min(method's K, kMaxCoverageK), overall.
        for (int k = 1; k <= std::min(e.methods[m].k, kMaxCoverageK); ++k, ++cov_row) {
          ASSERT_LT(cov_row, cov_rows.size());
          const std::vector<std::string>& r = cov_rows[cov_row];
          ASSERT_EQ(r.size(), 7u);
          EXPECT_EQ(r[0], e.splits[s].name);
          EXPECT_EQ(r[1], Name(against));
          EXPECT_EQ(r[2], e.methods[m].name);
          EXPECT_EQ(r[3], std::to_string(k));
          ExpectCsvNumber(r[4], t.overall.cov_k(k),
                          r[0] + "/" + r[1] + "/" + r[2] + " Cov_" + r[3]);
          ExpectCsvInterval(
              r, 5,
              IntervalsOf(e, static_cast<int>(m), static_cast<int>(s), against)->overall.cov[k - 1],
              r[0] + "/" + r[1] + "/" + r[2] + " Cov_" + r[3]);
        }
      }
    }
  }
  EXPECT_EQ(cov_row, cov_rows.size()) << "no extra cov_k rows";
}

/// The cells of a Markdown table line: "| a | b \| c |" holds "a" and "b | c".
std::vector<std::string> MarkdownCells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '\\' && i + 1 < line.size() && line[i + 1] == '|') {
      cell += '|';
      ++i;
    } else if (line[i] == '|') {
      // Drop the padding spaces.
      cells.push_back(cell.size() >= 2 ? cell.substr(1, cell.size() - 2) : cell);
      cell.clear();
    } else {
      cell += line[i];
    }
  }
  return cells;
}

TEST(ReportTest, MethodsTableComesFirstWithInputsAndTimes) {
  Evaluation e = EvaluationWithShortMethod();
  e.methods[0].inputs = "RGB → pose";
  e.methods[0].inference_ms = 37.5;
  e.methods[1].inputs = "point cloud | 2048 points → pose";  // unknown time
  e.methods[2].inference_ms = 0;                             // unknown inputs, known time
  const std::string dir = ::testing::TempDir() + "/report_methods_test";
  fs::remove_all(dir);
  const ReportFiles f = WriteReport(e, dir);

  // tables.md: the Methods table precedes the first split, one line per row.
  const std::string md = Read(f.tables_md);
  const size_t methods_at = md.find("\n## Methods\n"), split_at = md.find("\n## Split: ");
  ASSERT_NE(methods_at, std::string::npos) << md;
  ASSERT_NE(split_at, std::string::npos) << md;
  EXPECT_LT(methods_at, split_at);
  std::vector<std::vector<std::string>> lines;
  for (const std::string& l : SplitOn(md.substr(methods_at, split_at - methods_at), '\n')) {
    if (!l.empty() && l[0] == '|') lines.push_back(MarkdownCells(l));
  }
  ASSERT_EQ(lines.size(), 2 + e.methods.size()) << "header, rule, one line per row";
  EXPECT_EQ(lines[0], std::vector<std::string>({"Method", "Input → output", "K", "Candidates",
                                                "Inference (ms / scene)"}));
  for (size_t m = 0; m < e.methods.size(); ++m) {
    const EvaluatedMethod& method = e.methods[m];
    const std::vector<std::string>& row = lines[2 + m];
    ASSERT_EQ(row.size(), 5u) << method.name;
    EXPECT_EQ(row[0], method.name);
    EXPECT_EQ(row[1], method.inputs.empty() ? "—" : method.inputs) << method.name;
    EXPECT_EQ(row[2], std::to_string(method.k)) << method.name;
    EXPECT_EQ(row[3], std::to_string(method.candidates)) << method.name;
    if (std::isnan(method.inference_ms)) {
      EXPECT_EQ(row[4], "—") << method.name;
    } else {
      EXPECT_NEAR(std::stod(row[4]), method.inference_ms, 0.05) << method.name;
    }
  }

  // metrics.json: the same per row, null for an unknown time.
  const nlohmann::json j = nlohmann::json::parse(Read(f.metrics_json));
  ASSERT_EQ(j["methods"].size(), e.methods.size());
  for (size_t m = 0; m < e.methods.size(); ++m) {
    const nlohmann::json& jm = j["methods"][m];
    EXPECT_EQ(jm["name"], e.methods[m].name);
    EXPECT_EQ(jm["inputs"], e.methods[m].inputs);
    EXPECT_EQ(jm["k"], e.methods[m].k);
    EXPECT_EQ(jm["candidates"], e.methods[m].candidates);
    EXPECT_EQ(jm["source"], e.methods[m].source);
    ExpectJsonNumber(jm["inference_ms"], e.methods[m].inference_ms, e.methods[m].name);
  }
  EXPECT_TRUE(j["methods"][1]["inference_ms"].is_null());

  // index.html: the Methods section precedes the splits and holds the inputs.
  const std::string html = Read(f.index_html);
  const size_t html_methods = html.find("<section id=\"methods\">");
  ASSERT_NE(html_methods, std::string::npos);
  EXPECT_LT(html_methods, html.find("<section id=\"split-"));
  const std::string section =
      html.substr(html_methods, html.find("</section>", html_methods) - html_methods);
  EXPECT_NE(section.find("RGB → pose"), std::string::npos) << section;
  EXPECT_NE(section.find("37.5"), std::string::npos) << section;
}

TEST(ReportTest, VoxelIoUIsIntersectionOverUnion) {
  std::vector<uint8_t> a(kVoxelCount, 0), b(kVoxelCount, 0);
  EXPECT_EQ(VoxelIoU(a, b), 1.0) << "two empty grids agree";
  for (int v : {0, 1, 2, 3}) a[v] = 1;
  EXPECT_EQ(VoxelIoU(a, b), 0.0);
  for (int v : {2, 3, 4}) b[v] = 1;
  EXPECT_DOUBLE_EQ(VoxelIoU(a, b), 2.0 / 5.0);  // A ∩ B = {2, 3}, A ∪ B = {0 … 4}
  EXPECT_DOUBLE_EQ(VoxelIoU(b, a), 2.0 / 5.0);
  EXPECT_EQ(VoxelIoU(a, a), 1.0);
  EXPECT_THROW(VoxelIoU(a, std::vector<uint8_t>(8, 0)), std::invalid_argument);
}

/// The lines of the Markdown table that follows `heading` in `md`, as cells.
std::vector<std::vector<std::string>> MarkdownTableAfter(const std::string& md,
                                                         const std::string& heading) {
  const size_t at = md.find(heading);
  if (at == std::string::npos) return {};
  std::vector<std::vector<std::string>> lines;
  bool in_table = false;
  for (const std::string& l : SplitOn(md.substr(at + heading.size()), '\n')) {
    const bool row = !l.empty() && l[0] == '|';
    if (in_table && !row) break;
    if (row) lines.push_back(MarkdownCells(l));
    in_table = row;
  }
  return lines;
}

/// TinyEvaluation with a main split of scenes 0 and 1 and a shifted split of
/// scene 2. "Good" is the teacher; "Bad" its student (occupancy on every
/// scene); "Lone" a student whose teacher "Absent" is not evaluated.
Evaluation DistillationEvaluation() {
  Evaluation e = TinyEvaluation();
  const double none = std::numeric_limits<double>::quiet_NaN();
  e.splits = {{"main", "scenes 0 and 1", {0, 1}, ""},
              {"shifted", "scene 2", {2}, ""},
              {"challenging", "none", {}, "not available in this test"}};
  e.methods[0].iou_gt = {0.5, none, 0.9};  // scene 1: its file for that dataset has none
  e.methods[0].inference_ms = 20;
  e.methods[1].teacher = "Good";
  e.methods[1].iou_gt = {0.25, 0.75, 0.6};
  e.methods[1].iou_teacher = {0.2, none, 0.4};
  e.methods[1].inference_ms = 2.5;
  EvaluatedMethod lone = e.methods[0];
  lone.name = "Lone";
  lone.teacher = "Absent";
  lone.iou_gt = {1.0, 0.0, 0.5};
  e.methods.push_back(lone);
  EvaluatedMethod pose_only = e.methods[0];  // no occupancy: no line
  pose_only.name = "Pose only";
  pose_only.iou_gt.clear();
  e.methods.push_back(pose_only);
  return e;
}

TEST(ReportTest, DistillationTableHasTheMeanIoUsAndTheSplitsMetrics) {
  const Evaluation e = DistillationEvaluation();
  const OccupancySummary good = SummarizeOccupancy(e, 0, 0), bad = SummarizeOccupancy(e, 1, 0);
  EXPECT_EQ(good.gt_scenes, 1);
  EXPECT_DOUBLE_EQ(good.iou_gt, 0.5);
  EXPECT_EQ(good.teacher_scenes, 0);
  EXPECT_TRUE(std::isnan(good.iou_teacher));
  EXPECT_EQ(bad.gt_scenes, 2);
  EXPECT_DOUBLE_EQ(bad.iou_gt, (0.25 + 0.75) / 2);
  EXPECT_EQ(bad.teacher_scenes, 1);
  EXPECT_DOUBLE_EQ(bad.iou_teacher, 0.2);

  const std::string dir = ::testing::TempDir() + "/report_distillation_test";
  fs::remove_all(dir);
  const ReportFiles f = WriteReport(e, dir);
  const std::string md = Read(f.tables_md);
  // After the Methods table, before the splits.
  const size_t at = md.find("\n## Distillation\n");
  ASSERT_NE(at, std::string::npos) << md;
  EXPECT_LT(md.find("\n## Methods\n"), at);
  EXPECT_LT(at, md.find("\n## Split: "));
  const auto main = MarkdownTableAfter(md, "### Distillation: main (2 scenes)");
  ASSERT_EQ(main.size(), 2u + 3u) << "header, rule, Good, Bad, Lone (not Pose only)\n" << md;
  EXPECT_EQ(main[0],
            std::vector<std::string>({"Method", "Teacher", "IoU vs GT↑", "IoU vs teacher↑", "N_m↑",
                                      "σ_tip (cm)↑", "Cov_5 Direct (2)↑", "Cov_5 Corner (0)↑",
                                      "Cov_5 Wall† (0)↑", "Inference (ms / scene)"}));
  EXPECT_EQ(main[2][0], "Good");
  EXPECT_EQ(main[2][1], "—");
  EXPECT_EQ(main[2][2], "0.500");
  EXPECT_EQ(main[2][3], "—");
  EXPECT_EQ(main[3][0], "Bad");
  EXPECT_EQ(main[3][1], "Good");
  EXPECT_EQ(main[3][2], "0.500");  // (0.25 + 0.75) / 2
  EXPECT_EQ(main[3][3], "0.200");  // scene 1 has no teacher IoU
  EXPECT_EQ(main[3][9], "2.5");
  EXPECT_EQ(main[4][0], "Lone");
  EXPECT_EQ(main[4][3], "—");
  const auto shifted = MarkdownTableAfter(md, "### Distillation: shifted (1 scenes)");
  ASSERT_EQ(shifted.size(), 5u) << md;
  EXPECT_EQ(shifted[3][2], "0.600");
  EXPECT_EQ(shifted[3][3], "0.400");
  // The other numbers are the reconstructed-mesh tables' (the main table's
  // Cov_5, the multi-modality table's N_m and σ_tip).
  for (int s = 0; s < 2; ++s) {
    const auto& table = s == 0 ? main : shifted;
    for (int m = 0; m < 2; ++m) {
      const MetricsTable t = TabulateSplit(e, m, s, CostAgainst::kReconstructed);
      const std::vector<std::string>& row = table[2 + m];
      EXPECT_NEAR(std::stod(row[4]), t.overall.modes, 0.05) << row[0];
      EXPECT_NEAR(std::stod(row[5]), t.overall.sigma_tip_cm, 0.05) << row[0];
      for (int c = 0; c < kNumStrategies; ++c) {
        const MetricsSummary& sum = t.by_strategy[c];
        if (sum.scenes == 0) {
          EXPECT_EQ(row[6 + c], "—") << row[0];
        } else {
          EXPECT_NEAR(std::stod(row[6 + c]), sum.cov_k(5), 0.005) << row[0];
        }
      }
    }
  }
  // Footnotes: the teacher that was not evaluated, and the partial IoU.
  EXPECT_NE(md.find("- Lone: its teacher Absent was not evaluated (no prediction file of method "
                    "\"Absent\" was given), so IoU vs teacher is —"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("- Good: IoU vs GT over 1 of 2 scenes"), std::string::npos) << md;
  EXPECT_NE(md.find("- Bad: IoU vs teacher over 1 of 2 scenes"), std::string::npos) << md;

  // metrics.json: the same numbers, null where undefined.
  const nlohmann::json j = nlohmann::json::parse(Read(f.metrics_json));
  ASSERT_TRUE(j.contains("distillation"));
  const nlohmann::json& d = j["distillation"];
  EXPECT_EQ(d["against"], "reconstructed");
  ASSERT_EQ(d["splits"].size(), 2u);
  EXPECT_EQ(d["splits"][0]["name"], "main");
  EXPECT_EQ(d["splits"][1]["name"], "shifted");
  const nlohmann::json& rows = d["splits"][0]["rows"];
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1]["method"], "Bad");
  EXPECT_EQ(rows[1]["teacher"], "Good");
  EXPECT_DOUBLE_EQ(rows[1]["iou_gt"].get<double>(), bad.iou_gt);
  EXPECT_EQ(rows[1]["iou_gt_scenes"], 2);
  EXPECT_DOUBLE_EQ(rows[1]["iou_teacher"].get<double>(), bad.iou_teacher);
  EXPECT_EQ(rows[1]["iou_teacher_scenes"], 1);
  EXPECT_TRUE(rows[0]["iou_teacher"].is_null());
  const MetricsTable t = TabulateSplit(e, 1, 0, CostAgainst::kReconstructed);
  ExpectJsonNumber(rows[1]["n_m"], t.overall.modes, "Bad");
  ExpectJsonNumber(rows[1]["cov_5"]["Direct"], t.by_strategy[0].cov_k(5), "Bad");
  EXPECT_TRUE(rows[1]["cov_5"]["Corner"].is_null()) << "no Corner scene";
  EXPECT_EQ(rows[1]["inference_ms"], 2.5);

  // index.html: a section of its own, linked from the navigation.
  const std::string html = Read(f.index_html);
  EXPECT_NE(html.find("<section id=\"distillation\">"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"#distillation\">"), std::string::npos);
}

TEST(ReportTest, NoDistillationTableWithoutOccupancy) {
  Evaluation e = TinyEvaluation();
  e.methods[1].teacher = "Good";  // a teacher alone does not make the table
  const std::string dir = ::testing::TempDir() + "/report_no_distillation_test";
  fs::remove_all(dir);
  const ReportFiles f = WriteReport(e, dir);
  EXPECT_EQ(Read(f.tables_md).find("Distillation"), std::string::npos);
  EXPECT_EQ(Read(f.index_html).find("distillation"), std::string::npos);
  EXPECT_FALSE(nlohmann::json::parse(Read(f.metrics_json)).contains("distillation"));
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
}  // namespace stowsim::eval
