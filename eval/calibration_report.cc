// The calibration report's files (eval/calibration.h): calibration.md,
// calibration.json, scenes.csv, and the summary `stowsim calibrate` prints.
// Tested in tests/eval/calibration_test.cc.
#include <cmath>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "eval/calibration.h"
#include "eval/internal/report_format.h"

namespace stowsim::eval {
namespace {

using internal::Fixed;

/// `v` as its unit reads: counts whole (1 decimal when a quantile falls
/// between), cm and Cov_5 with 2 decimals, shares in percent, GCU with 3.
std::string Value(double v, CellUnit unit) {
  if (!std::isfinite(v)) return "—";
  switch (unit) {
    case CellUnit::kCount:
      return v == std::floor(v) ? Fixed(v, 0) : Fixed(v, 1);
    case CellUnit::kCm:
    case CellUnit::kCov:
      return Fixed(v, 2);
    case CellUnit::kShare:
      return Fixed(100 * v, 1) + " %";
    case CellUnit::kGcu:
      return Fixed(v, 3);
  }
  return Fixed(v);
}

std::string Interval(const CalibrationCell& c) {
  if (!std::isfinite(c.ci_low) || !std::isfinite(c.ci_high)) return "—";
  return "[" + Value(c.ci_low, c.unit) + ", " + Value(c.ci_high, c.unit) + "]";
}

/// "N of M verdicts pass" with what the rest did.
std::string CountsLine(const VerdictCounts& c) {
  std::string line =
      std::to_string(c.pass) + " of " + std::to_string(c.verdicts) + " verdicts pass";
  if (c.fail > 0 || c.no_data > 0) {
    line += " (" + std::to_string(c.fail) + " fail";
    if (c.no_data > 0) line += ", " + std::to_string(c.no_data) + " without data";
    line += ")";
  }
  return line;
}

std::string FamilyHeading(const FamilyCalibration& f) {
  std::string h = f.family + ": " + std::to_string(f.scenes) + " scenes";
  if (f.paper) return h + ", held against " + f.paper->name;
  return h + ", no paper row (figures without verdicts)";
}

std::string PaperLine(const PaperRow& row) {
  std::string line = "Paper row " + row.name + " (" + (row.derived ? "derived: " : "") +
                     row.source + ", " + std::to_string(row.total_cycles()) + " cycles)";
  if (!row.description.empty()) line += ": " + row.description;
  return line + ".";
}

/// One family's table; `verdicts_only` keeps the cells with a rule.
internal::Table FamilyTable(const FamilyCalibration& f, bool verdicts_only) {
  internal::Table t;
  t.columns = {"statistic", "strategy", "value", "95 % CI", "paper", "rule", "verdict"};
  std::string last;
  for (const CalibrationCell& c : f.cells) {
    if (verdicts_only && c.verdict == Verdict::kNone) continue;
    const std::string label = verdicts_only || c.label != last ? c.label : "";
    last = c.label;
    t.rows.push_back({label, StrategyGroupName(c.group), Value(c.value, c.unit), Interval(c),
                      std::isnan(c.paper) ? "" : Value(c.paper, c.unit), c.rule, Name(c.verdict)});
  }
  return t;
}

nlohmann::json Number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json CountsJson(const VerdictCounts& c) {
  return {{"verdicts", c.verdicts}, {"pass", c.pass}, {"fail", c.fail}, {"no_data", c.no_data}};
}

nlohmann::json PaperRowJson(const PaperRow& row) {
  nlohmann::json j = {{"name", row.name},
                      {"description", row.description},
                      {"source", row.source},
                      {"derived", row.derived},
                      {"cycles", nlohmann::json::object()},
                      {"mix", nlohmann::json::object()},
                      {"c_avg_cm", nlohmann::json::object()},
                      {"viol_pct", nlohmann::json::object()}};
  for (int g = 0; g < kNumStrategyGroups; ++g) {
    const std::string name = StrategyGroupName(g);
    j["cycles"][name] = g == kAllStrategies ? row.total_cycles() : row.cycles[g];
    j["mix"][name] = Number(row.mix(g));
    j["c_avg_cm"][name] = Number(row.c_avg_cm[g]);
    j["viol_pct"][name] = Number(row.viol_pct[g]);
  }
  return j;
}

/// A CSV field: quoted when it holds a comma, a quote or a line break.
std::string CsvText(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

std::string FormatCalibrationMarkdown(const Calibration& c) {
  std::ostringstream o;
  o << "# Calibration against the paper's real production\n\n";
  o << "Paper figures: `" << c.paper_file << "`. Datasets:";
  for (const std::string& d : c.datasets) o << " `" << d << "`";
  o << ".\n\n";
  o << "Each value is computed over a family's scenes; the 95 % CI is a percentile bootstrap "
       "over them ("
    << c.bootstrap << " resamples of the scenes with replacement, seed " << c.seed
    << "; a strategy's cell over the resampled scenes of that strategy). Verdicts are judged "
       "on the value; \"no data\" (the statistic is undefined here, e.g. no stored replay) "
       "does not pass. Rules: Production C_avg (reconstruction) within ±max("
    << Fixed(100 * c.rules.c_avg_relative, 0) << " % of the paper's, "
    << Fixed(c.rules.c_avg_absolute_cm, 2) << " cm) per strategy; Production Viol "
    << "(reconstruction, All) at most the family's limit; the strategy mix within ±"
    << Fixed(c.rules.mix_points, 0) << " points; the Oracle's Cov_5 (reconstruction) ≥ "
    << Fixed(c.rules.oracle_cov5_min, 2) << " in every strategy; production replay success ≥ "
    << Fixed(100 * c.rules.replay_success_min, 0)
    << " %; where the family has one, its GCU limit in every episode.\n";
  for (const FamilyCalibration& f : c.families) {
    o << "\n## " << FamilyHeading(f) << "\n\n";
    if (f.paper) o << PaperLine(*f.paper) << "\n";
    o << "Datasets:";
    for (const std::string& d : f.datasets) o << " `" << d << "`";
    o << ".\n\n" << internal::MarkdownTable(FamilyTable(f, false)) << "\n";
    if (f.paper) o << f.family << ": " << CountsLine(f.counts) << ".\n";
  }
  if (!c.families_without_data.empty()) {
    o << "\nFamilies of the paper file without scenes here:";
    for (const std::string& f : c.families_without_data) o << " " << f;
    o << ".\n";
  }
  o << "\n**" << CountsLine(c.counts) << ".**\n";
  return o.str();
}

std::string FormatCalibrationSummary(const Calibration& c) {
  std::ostringstream o;
  for (const FamilyCalibration& f : c.families) {
    o << FamilyHeading(f) << "\n";
    if (!f.paper) continue;
    o << internal::TextTable(FamilyTable(f, true));
    o << f.family << ": " << CountsLine(f.counts) << "\n\n";
  }
  for (const std::string& f : c.families_without_data) {
    o << "(no scenes of paper family " << f << ")\n";
  }
  o << "Overall: " << CountsLine(c.counts) << "\n";
  return o.str();
}

std::string FormatCalibrationJson(const Calibration& c) {
  nlohmann::json j = {{"paper", c.paper_file},
                      {"bootstrap", c.bootstrap},
                      {"seed", c.seed},
                      {"datasets", c.datasets},
                      {"rules",
                       {{"c_avg_relative", c.rules.c_avg_relative},
                        {"c_avg_absolute_cm", c.rules.c_avg_absolute_cm},
                        {"mix_points", c.rules.mix_points},
                        {"oracle_cov5_min", c.rules.oracle_cov5_min},
                        {"replay_success_min", c.rules.replay_success_min}}},
                      {"summary", CountsJson(c.counts)},
                      {"families_without_data", c.families_without_data},
                      {"families", nlohmann::json::array()}};
  for (const FamilyCalibration& f : c.families) {
    nlohmann::json jf = {{"family", f.family},
                         {"datasets", f.datasets},
                         {"scenes", f.scenes},
                         {"paper", f.paper ? PaperRowJson(*f.paper) : nlohmann::json(nullptr)},
                         {"summary", CountsJson(f.counts)},
                         {"cells", nlohmann::json::array()}};
    for (const CalibrationCell& cell : f.cells) {
      jf["cells"].push_back(
          {{"statistic", cell.statistic},
           {"label", cell.label},
           {"strategy", StrategyGroupName(cell.group)},
           {"unit", Name(cell.unit)},
           {"value", Number(cell.value)},
           {"ci", {Number(cell.ci_low), Number(cell.ci_high)}},
           {"paper", Number(cell.paper)},
           {"rule", cell.rule},
           {"verdict", cell.verdict == Verdict::kNone ? nlohmann::json(nullptr)
                                                      : nlohmann::json(Name(cell.verdict))}});
    }
    j["families"].push_back(jf);
  }
  return j.dump(2) + "\n";
}

std::string FormatCalibrationScenesCsv(const Calibration& c) {
  std::ostringstream o;
  o << "dataset,episode,family,strategy,gcu,items,production_cost_reconstructed,"
       "production_cost_true,violation_reconstructed,violation_true,oracle_cov5_reconstructed,"
       "replay_success\n";
  for (const CalibrationScene& s : c.scenes) {
    o << CsvText(s.dataset) << "," << s.episode << "," << CsvText(s.family) << ","
      << Name(s.strategy) << "," << internal::Csv(s.gcu) << "," << s.items << ","
      << internal::Csv(s.production_cost[0]) << "," << internal::Csv(s.production_cost[1]) << ","
      << s.production_violation[0] << "," << s.production_violation[1] << "," << s.oracle_cov5
      << "," << (s.replay_success ? (*s.replay_success ? "1" : "0") : "") << "\n";
  }
  return o.str();
}

CalibrationFiles WriteCalibration(const Calibration& calibration, const std::string& out_dir) {
  std::filesystem::create_directories(out_dir);
  CalibrationFiles files{out_dir + "/calibration.md", out_dir + "/calibration.json",
                         out_dir + "/scenes.csv"};
  WriteTextAtomically(files.markdown, FormatCalibrationMarkdown(calibration));
  WriteTextAtomically(files.json, FormatCalibrationJson(calibration));
  WriteTextAtomically(files.csv, FormatCalibrationScenesCsv(calibration));
  return files;
}

}  // namespace stowsim::eval
