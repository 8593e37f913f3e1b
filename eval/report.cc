#include "eval/report.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "eval/internal/gallery.h"
#include "eval/internal/report_charts.h"
#include "eval/internal/report_format.h"
#include "eval/internal/report_tables.h"
#include "validator/metrics.h"

namespace stowsim::eval {
namespace {

using internal::ClutterChart;
using internal::Column;
using internal::CovKChart;
using internal::CovKTable;
using internal::Csv;
using internal::DistillationNotes;
using internal::DistillationSplitNotes;
using internal::DistillationSplits;
using internal::DistillationTable;
using internal::Escape;
using internal::GapTable;
using internal::HtmlTable;
using internal::kColumnNames;
using internal::kHeadlineK;
using internal::MainTable;
using internal::MarkdownTable;
using internal::MethodsTable;
using internal::MultimodalTable;
using internal::Table;
using validator::kMaxCoverageK;
using validator::kNumStrategies;
using validator::MetricsSummary;
using validator::MetricsTable;

std::string SplitSection(const Evaluation& e, int split) {
  const Split& s = e.splits[split];
  std::ostringstream o;
  o << "<section id=\"split-" << Escape(s.name) << "\">\n<h2>Split: " << Escape(s.name) << " ("
    << s.scenes.size() << " scenes)</h2>\n<p>" << Escape(s.description) << ".</p>\n";
  if (!s.note.empty()) o << "<p class=\"note\">" << Escape(s.note) << "</p>\n";
  if (s.scenes.empty()) return o.str() + "</section>\n";
  for (int g = 0; g < kNumCostAgainst; ++g) {
    const auto against = static_cast<CostAgainst>(g);
    o << "<h3>Cost and coverage against " << Name(against) << " meshes"
      << (against == CostAgainst::kReconstructed ? " (the paper's protocol)" : "") << "</h3>\n"
      << HtmlTable(MainTable(e, split, against));
  }
  o << "<h3>Gap: reconstructed − true</h3>\n<p>Positive ΔC_avg: the reconstruction makes the "
       "predictions look worse than they are on the true geometry.</p>\n"
    << HtmlTable(GapTable(e, split));
  for (int g = 0; g < kNumCostAgainst; ++g) {
    const auto against = static_cast<CostAgainst>(g);
    o << "<h3>Multi-modality against " << Name(against) << " meshes</h3>\n"
      << HtmlTable(MultimodalTable(e, split, against));
  }
  o << "<h3>Cov_K curves</h3>\n<div class=\"charts\">";
  for (int g = 0; g < kNumCostAgainst; ++g) o << CovKChart(e, split, static_cast<CostAgainst>(g));
  o << "</div>\n";
  if (split == 0) {
    o << "<h3>Clutter</h3>\n<div class=\"charts\">";
    for (int g = 0; g < kNumCostAgainst; ++g) {
      o << ClutterChart(e, split, static_cast<CostAgainst>(g), false);
      o << ClutterChart(e, split, static_cast<CostAgainst>(g), true);
    }
    o << "</div>\n";
  }
  return o.str() + "</section>\n";
}

/// What the Distillation table shows (HTML and Markdown).
constexpr const char* kDistillationText =
    "One line per method whose prediction files give blade occupancy (Ô_blade thresholded at "
    "0.5). IoU vs GT: mean over the split's scenes of the voxel IoU with the episode's "
    "perception blade channel (O_blade of the executed critical pose, the VulcanVoxel training "
    "target). IoU vs teacher: for a distilled student (its files' teacher attribute), the mean "
    "voxel IoU with the teacher's occupancy, episode by episode. Two empty grids have IoU 1. "
    "N_m, σ_tip (all strategies) and Cov_5 per strategy are the split's numbers against "
    "reconstructed meshes (the paper's protocol), as in its tables; inference is the files' "
    "own time per scene.";

std::string DistillationSection(const Evaluation& e) {
  std::ostringstream o;
  o << "<section id=\"distillation\">\n<h2>Distillation</h2>\n<p>" << Escape(kDistillationText)
    << "</p>\n";
  const std::vector<std::string> notes = DistillationNotes(e);
  for (const std::string& n : notes) o << "<p class=\"note\">" << Escape(n) << "</p>\n";
  for (int s : DistillationSplits(e)) {
    const Split& split = e.splits[s];
    o << "<h3>Split: " << Escape(split.name) << " (" << split.scenes.size() << " scenes)</h3>\n";
    if (split.scenes.empty()) {
      o << "<p class=\"note\">" << Escape(split.note) << "</p>\n";
      continue;
    }
    for (const std::string& n : DistillationSplitNotes(e, s))
      o << "<p class=\"note\">" << Escape(n) << "</p>\n";
    o << HtmlTable(DistillationTable(e, s));
  }
  return o.str() + "</section>\n";
}

std::string DistillationMarkdown(const Evaluation& e) {
  std::ostringstream o;
  o << "\n## Distillation\n\n" << kDistillationText << "\n";
  const std::vector<std::string> notes = DistillationNotes(e);
  if (!notes.empty()) o << "\n";
  for (const std::string& n : notes) o << "- " << n << "\n";
  for (int s : DistillationSplits(e)) {
    const Split& split = e.splits[s];
    o << "\n### Distillation: " << split.name << " (" << split.scenes.size() << " scenes)\n\n";
    if (split.scenes.empty()) {
      o << split.note << "\n";
      continue;
    }
    const std::vector<std::string> split_notes = DistillationSplitNotes(e, s);
    for (const std::string& n : split_notes) o << "- " << n << "\n";
    o << (split_notes.empty() ? "" : "\n") << MarkdownTable(DistillationTable(e, s));
  }
  return o.str();
}

/// An interval as [low, high]; null where there is none.
nlohmann::json IntervalJson(const Interval* i) {
  if (!i || std::isnan(i->low)) return nullptr;
  return nlohmann::json::array({i->low, i->high});
}

/// A summary's intervals under the names of SummaryJson (Cov_K only for k <= m.k).
nlohmann::json IntervalsJson(const EvaluatedMethod& m, const SummaryIntervals& i) {
  nlohmann::json cov = nlohmann::json::object();
  for (int k = 1; k <= kMaxCoverageK; ++k)
    cov[std::to_string(k)] = m.k < k ? nlohmann::json(nullptr) : IntervalJson(&i.cov[k - 1]);
  return {{"c_avg", IntervalJson(&i.c_avg)},
          {"viol", IntervalJson(&i.viol)},
          {"cov_k", cov},
          {"sigma_tip_cm", IntervalJson(&i.sigma_tip_cm)},
          {"n_m", IntervalJson(&i.modes)},
          {"valid_fraction", IntervalJson(&i.valid_fraction)},
          {"replay_top1", IntervalJson(&i.replay_top1)},
          {"replay_best_of_5", IntervalJson(&i.replay_best_of_5)}};
}

nlohmann::json SummaryJson(const EvaluatedMethod& m, const MetricsSummary& s,
                           const SummaryIntervals* intervals) {
  const auto num = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  nlohmann::json cov = nlohmann::json::object();
  for (int k = 1; k <= kMaxCoverageK; ++k)
    cov[std::to_string(k)] = m.k < k ? nlohmann::json(nullptr) : num(s.cov_k(k));
  return {{"scenes", s.scenes},
          {"missing", s.missing},
          {"scored", s.scored},
          {"c_avg", num(s.c_avg)},
          {"violations", s.violations},
          {"viol", num(s.viol)},
          {"cov_k", cov},
          {"multimodal_scenes", s.multimodal_scenes},
          {"sigma_tip_cm", num(s.sigma_tip_cm)},
          {"n_m", num(s.modes)},
          {"valid_fraction", num(s.valid_fraction)},
          {"replay_scenes", s.replay_scenes},
          {"replay_top1", num(s.replay_top1)},
          {"replay_best_of_5", num(s.replay_best_of_5)},
          {"ci95", intervals ? IntervalsJson(m, *intervals) : nlohmann::json(nullptr)}};
}

/// metrics.json's "distillation": per split (main, shifted) one entry per row
/// that gives blade occupancy, with the numbers of DistillationTable.
nlohmann::json DistillationJson(const Evaluation& e) {
  const auto num = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  nlohmann::json j = {{"against", Name(CostAgainst::kReconstructed)},
                      {"notes", DistillationNotes(e)},
                      {"splits", nlohmann::json::array()}};
  for (int s : DistillationSplits(e)) {
    const Split& split = e.splits[s];
    nlohmann::json js = {{"name", split.name},
                         {"scenes", split.scenes.size()},
                         {"notes", DistillationSplitNotes(e, s)},
                         {"rows", nlohmann::json::array()}};
    for (size_t m = 0; m < e.methods.size(); ++m) {
      const EvaluatedMethod& method = e.methods[m];
      if (method.iou_gt.empty()) continue;
      const OccupancySummary o = SummarizeOccupancy(e, static_cast<int>(m), s);
      const MetricsTable t = TabulateSplit(e, static_cast<int>(m), s, CostAgainst::kReconstructed);
      const TableIntervals* ti =
          IntervalsOf(e, static_cast<int>(m), s, CostAgainst::kReconstructed);
      nlohmann::json cov = nlohmann::json::object(), cov_ci = nlohmann::json::object();
      for (int c = 0; c < kNumStrategies; ++c) {
        const bool shown = method.k >= kHeadlineK;
        cov[kColumnNames[c]] =
            shown ? num(Column(t, c).cov_k(kHeadlineK)) : nlohmann::json(nullptr);
        cov_ci[kColumnNames[c]] =
            shown && ti ? IntervalJson(&ti->by_strategy[c].cov[kHeadlineK - 1]) : nullptr;
      }
      js["rows"].push_back(
          {{"method", method.name},
           {"teacher", method.teacher},
           {"iou_gt", num(o.iou_gt)},
           {"iou_gt_scenes", o.gt_scenes},
           {"iou_teacher", num(o.iou_teacher)},
           {"iou_teacher_scenes", o.teacher_scenes},
           {"n_m", num(t.overall.modes)},
           {"n_m_ci95", ti ? IntervalJson(&ti->overall.modes) : nullptr},
           {"sigma_tip_cm", num(t.overall.sigma_tip_cm)},
           {"sigma_tip_cm_ci95", ti ? IntervalJson(&ti->overall.sigma_tip_cm) : nullptr},
           {"cov_5", cov},
           {"cov_5_ci95", cov_ci},
           {"inference_ms", num(method.inference_ms)}});
    }
    j["splits"].push_back(js);
  }
  return j;
}

/// How the intervals were made (index.html, tables.md, metrics.json).
constexpr const char* kBootstrapText =
    "95 % percentile bootstrap intervals over scenes, in brackets: each split's scenes "
    "resampled with replacement, every row on the same resamples, per strategy over the "
    "resampled scenes of that strategy; they show scene-to-scene variance only, not training "
    "seed variance.";

/// The sentence on the intervals: resamples and seed, or that there are none.
std::string BootstrapSentence(const Evaluation& e) {
  if (e.bootstrap <= 0) return "No bootstrap intervals (--bootstrap 0).";
  return std::string(kBootstrapText) + " " + std::to_string(e.bootstrap) + " resamples, seed " +
         std::to_string(e.bootstrap_seed) + " (--bootstrap, --bootstrap-seed).";
}

constexpr const char* kStyle = R"(
body { font-family: sans-serif; margin: 1.5em; max-width: 1400px; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.2em; font-size: 13px; }
th, td { border: 1px solid #ccc; padding: 3px 7px; text-align: right; }
th.row { text-align: left; }
th.group { text-align: center; background: #f2f2f2; }
thead th { background: #f8f8f8; }
.note { color: #8a5300; }
.charts svg { margin-right: 1em; }
.scene img { max-width: 48%; margin-right: 1%; border: 1px solid #ccc; }
code { background: #f4f4f4; }
)";

/// index.html: the introduction and notes, the Methods table, the Distillation
/// section when some row gives blade occupancy, one section per split, the
/// gallery and the rows' sources.
std::string ReportHtml(const Evaluation& e, const std::vector<std::string>& notes,
                       const std::string& gallery) {
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
          "<title>stowsim evaluation report</title>\n<style>"
       << kStyle << "</style>\n</head>\n<body>\n<h1>stowsim evaluation report</h1>\n";
  html << "<p>" << e.scenes.size() << " scenes from";
  for (const std::string& d : e.datasets) html << " <code>" << Escape(d) << "</code>";
  html << ". C_total in cm; valid = C_total &lt; 1.0; Viol = fraction of scenes whose top-1 "
          "penetrates some element deeper than its margin (count in brackets); Cov_5 = fraction "
          "of scenes with a valid pose among the top 5 (— where a method gives fewer than 5); "
          "σ_tip (cm), N_m (DBSCAN ε 3 cm, min 5) and Cov (mean valid fraction) over up to 100 "
          "candidates. † Wall omits the reach cost and uses 5 cm side margins. Definitions: "
          "docs/metrics.md. "
       << Escape(BootstrapSentence(e)) << "</p>\n";
  if (!notes.empty()) {
    html << "<ul class=\"note\">\n";
    for (const std::string& n : notes) html << "<li>" << Escape(n) << "</li>\n";
    html << "</ul>\n";
  }
  const bool distillation = internal::AnyOccupancy(e);
  html << "<nav><p><a href=\"#methods\">methods</a> · ";
  if (distillation) html << "<a href=\"#distillation\">distillation</a> · ";
  for (const Split& s : e.splits)
    html << "<a href=\"#split-" << Escape(s.name) << "\">" << Escape(s.name) << "</a> · ";
  html << "<a href=\"#gallery\">gallery</a> · <a href=\"#sources\">sources</a></p></nav>\n";
  html << "<section id=\"methods\">\n<h2>Methods</h2>\n<p>Inference: the method's own "
          "measured mean wall time per scene (network + pose extraction, no file I/O), as its "
          "prediction files state it; — where unknown.</p>\n"
       << HtmlTable(MethodsTable(e)) << "</section>\n";
  if (distillation) html << DistillationSection(e);
  for (size_t s = 0; s < e.splits.size(); ++s) html << SplitSection(e, static_cast<int>(s));
  html << gallery;
  html << "<section id=\"sources\">\n<h2>Sources</h2>\n";
  Table sources;
  sources.columns = {"Method", "source"};
  for (const EvaluatedMethod& m : e.methods) sources.rows.push_back({m.name, m.source});
  html << HtmlTable(sources) << "</section>\n</body>\n</html>\n";
  return html.str();
}

/// tables.md's section of split `s`: its tables against each kind of mesh and the gap.
std::string SplitMarkdown(const Evaluation& e, int s) {
  const Split& split = e.splits[s];
  std::ostringstream md;
  md << "\n## Split: " << split.name << " (" << split.scenes.size() << " scenes)\n\n"
     << split.description << ".\n";
  if (!split.note.empty()) md << "\n" << split.note << "\n";
  if (split.scenes.empty()) return md.str();
  for (int g = 0; g < kNumCostAgainst; ++g) {
    const auto against = static_cast<CostAgainst>(g);
    md << "\n### Cost and coverage against " << Name(against) << " meshes\n\n"
       << MarkdownTable(MainTable(e, s, against));
    md << "\n### Multi-modality against " << Name(against) << " meshes\n\n"
       << MarkdownTable(MultimodalTable(e, s, against));
    md << "\n### Cov_K against " << Name(against) << " meshes\n\n"
       << MarkdownTable(CovKTable(e, s, against));
  }
  md << "\n### Gap: reconstructed − true\n\n" << MarkdownTable(GapTable(e, s));
  return md.str();
}

/// tables.md: the notes, the Methods (and Distillation) tables, one section per split.
std::string ReportMarkdown(const Evaluation& e, const std::vector<std::string>& notes) {
  std::ostringstream md;
  md << "# stowsim evaluation\n\n"
     << e.scenes.size() << " scenes. Definitions: docs/metrics.md. " << BootstrapSentence(e)
     << "\n\n";
  for (const std::string& n : notes) md << "- " << n << "\n";
  md << (notes.empty() ? "" : "\n") << "## Methods\n\n" << MarkdownTable(MethodsTable(e));
  if (internal::AnyOccupancy(e)) md << DistillationMarkdown(e);
  for (size_t s = 0; s < e.splits.size(); ++s) md << SplitMarkdown(e, static_cast<int>(s));
  return md.str();
}

/// main.csv, multimodal.csv and cov_k.csv, their header lines first; filled
/// split by split with metrics.json's results.
struct ResultCsvs {
  ResultCsvs() {
    main << "split,against,method,strategy,scenes,missing,scored,c_avg,violations,viol,cov_5,"
            "replay_scenes,replay_top1,replay_best_of_5,c_avg_lo,c_avg_hi,viol_lo,viol_hi,"
            "cov_5_lo,cov_5_hi,replay_top1_lo,replay_top1_hi,replay_best_of_5_lo,"
            "replay_best_of_5_hi\n";
    multimodal << "split,against,method,strategy,multimodal_scenes,sigma_tip_cm,n_m,"
                  "valid_fraction,sigma_tip_cm_lo,sigma_tip_cm_hi,n_m_lo,n_m_hi,"
                  "valid_fraction_lo,valid_fraction_hi\n";
    cov_k << "split,against,method,k,cov,cov_lo,cov_hi\n";
  }

  std::ostringstream main, multimodal, cov_k;
};

/// One row's results of split `s` against one kind of mesh: its metrics.json
/// entry per column; its lines of the CSVs go to `csv`.
nlohmann::json RowResults(const Evaluation& e, int m, int s, CostAgainst against, ResultCsvs* csv) {
  const Split& split = e.splits[s];
  const EvaluatedMethod& method = e.methods[m];
  const MetricsTable t = TabulateSplit(e, m, s, against);
  const TableIntervals* ti = IntervalsOf(e, m, s, against);
  // An interval's two CSV cells, empty where there is none.
  const auto cells = [](const Interval* i, bool shown = true) {
    return shown && i ? "," + Csv(i->low) + "," + Csv(i->high) : std::string(",,");
  };
  nlohmann::json jm = nlohmann::json::object();
  for (int c = 0; c <= kNumStrategies; ++c) {
    const MetricsSummary& sum = Column(t, c);
    const SummaryIntervals* i = internal::ColumnIntervals(ti, c);
    jm[kColumnNames[c]] = SummaryJson(method, sum, i);
    const std::string prefix =
        split.name + "," + Name(against) + "," + method.name + "," + kColumnNames[c] + ",";
    csv->main << prefix << sum.scenes << "," << sum.missing << "," << sum.scored << ","
              << Csv(sum.c_avg) << "," << sum.violations << "," << Csv(sum.viol) << ","
              << (method.k < kHeadlineK ? "" : Csv(sum.cov_k(kHeadlineK))) << ","
              << sum.replay_scenes << "," << Csv(sum.replay_top1) << ","
              << Csv(sum.replay_best_of_5) << cells(i ? &i->c_avg : nullptr)
              << cells(i ? &i->viol : nullptr)
              << cells(i ? &i->cov[kHeadlineK - 1] : nullptr, method.k >= kHeadlineK)
              << cells(i ? &i->replay_top1 : nullptr) << cells(i ? &i->replay_best_of_5 : nullptr)
              << "\n";
    csv->multimodal << prefix << sum.multimodal_scenes << "," << Csv(sum.sigma_tip_cm) << ","
                    << Csv(sum.modes) << "," << Csv(sum.valid_fraction)
                    << cells(i ? &i->sigma_tip_cm : nullptr) << cells(i ? &i->modes : nullptr)
                    << cells(i ? &i->valid_fraction : nullptr) << "\n";
  }
  for (int k = 1; k <= kMaxCoverageK && k <= method.k; ++k) {
    csv->cov_k << split.name << "," << Name(against) << "," << method.name << "," << k << ","
               << Csv(t.overall.cov_k(k)) << cells(ti ? &ti->overall.cov[k - 1] : nullptr) << "\n";
  }
  return jm;
}

/// metrics.json's entry of split `s`, with its results per kind of mesh and row.
nlohmann::json SplitJson(const Evaluation& e, int s, ResultCsvs* csv) {
  const Split& split = e.splits[s];
  nlohmann::json js = {{"name", split.name},
                       {"description", split.description},
                       {"scenes", split.scenes.size()},
                       {"note", split.note}};
  js["results"] = nlohmann::json::object();
  for (int g = 0; g < kNumCostAgainst; ++g) {
    const auto against = static_cast<CostAgainst>(g);
    nlohmann::json jg = nlohmann::json::object();
    for (size_t m = 0; m < e.methods.size(); ++m)
      jg[e.methods[m].name] = RowResults(e, static_cast<int>(m), s, against, csv);
    js["results"][Name(against)] = jg;
  }
  return js;
}

/// metrics.json: the datasets, notes, rows, distillation and splits; the
/// splits' CSV lines go to `csv`.
nlohmann::json MetricsJson(const Evaluation& e, const std::vector<std::string>& notes,
                           ResultCsvs* csv) {
  nlohmann::json j;
  j["datasets"] = e.datasets;
  j["scenes"] = e.scenes.size();
  j["notes"] = notes;
  j["bootstrap"] = {{"resamples", e.bootstrap},
                    {"seed", e.bootstrap_seed},
                    {"level", 0.95},
                    {"what", kBootstrapText}};
  j["methods"] = nlohmann::json::array();
  for (const EvaluatedMethod& m : e.methods) {
    j["methods"].push_back(
        {{"name", m.name},
         {"inputs", m.inputs},
         {"k", m.k},
         {"candidates", m.candidates},
         {"inference_ms",
          std::isfinite(m.inference_ms) ? nlohmann::json(m.inference_ms) : nlohmann::json(nullptr)},
         {"source", m.source}});
  }
  if (internal::AnyOccupancy(e)) j["distillation"] = DistillationJson(e);
  j["splits"] = nlohmann::json::array();
  for (size_t s = 0; s < e.splits.size(); ++s)
    j["splits"].push_back(SplitJson(e, static_cast<int>(s), csv));
  return j;
}

/// The report's file names in `out_dir`.
ReportFiles ReportPaths(const std::string& out_dir) {
  const auto path = [&out_dir](const char* name) {
    return (std::filesystem::path(out_dir) / name).string();
  };
  ReportFiles files;
  files.index_html = path("index.html");
  files.tables_md = path("tables.md");
  files.metrics_json = path("metrics.json");
  files.main_csv = path("main.csv");
  files.multimodal_csv = path("multimodal.csv");
  files.cov_k_csv = path("cov_k.csv");
  return files;
}

}  // namespace

std::string FormatMainTableText(const Evaluation& evaluation, int split, CostAgainst against) {
  return internal::TextTable(MainTable(evaluation, split, against, false));
}

bool ProjectPlate(const BladeSpec& blade, const BladePlacement& placement,
                  const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& X_BC,
                  std::vector<cv::Point2f>* corners) {
  corners->clear();
  const Eigen::Isometry3d X_CB = X_BC.inverse();
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d p_P((i & 1) ? placement.extension : 0.0,
                              ((i & 2) ? 0.5 : -0.5) * blade.thickness,
                              ((i & 4) ? 0.5 : -0.5) * blade.height);
    cv::Point2f uv;
    if (!internal::ProjectPoint(intrinsics, X_CB, placement.X_BP * p_P, &uv)) return false;
    corners->push_back(uv);
  }
  return true;
}

ReportFiles WriteReport(const Evaluation& e, const std::string& out_dir) {
  std::filesystem::create_directories(out_dir);
  const ReportFiles files = ReportPaths(out_dir);
  std::vector<std::string> notes = e.notes;
  const std::string gallery = internal::GallerySection(e, &notes);  // may add notes
  ResultCsvs csv;
  const nlohmann::json metrics = MetricsJson(e, notes, &csv);
  WriteTextAtomically(files.index_html, ReportHtml(e, notes, gallery));
  WriteTextAtomically(files.tables_md, ReportMarkdown(e, notes));
  WriteTextAtomically(files.metrics_json, metrics.dump(1) + "\n");
  WriteTextAtomically(files.main_csv, csv.main.str());
  WriteTextAtomically(files.multimodal_csv, csv.multimodal.str());
  WriteTextAtomically(files.cov_k_csv, csv.cov_k.str());
  return files;
}

}  // namespace stowsim::eval
