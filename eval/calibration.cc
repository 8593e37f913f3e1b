// The calibration report's figures and verdicts (eval/calibration.h); its
// files are written by eval/calibration_report.cc.
#include "eval/calibration.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/errors.h"
#include "core/progress.h"
#include "core/rng.h"
#include "eval/evaluate.h"
#include "eval/internal/bootstrap.h"

namespace stowsim::eval {
namespace {

using validator::kNumStrategies;

/// The paper's high-clutter threshold (its GCU > 50 % table; eval's split).
constexpr double kHighClutterGcu = 0.5;
constexpr int kCov5 = 5;

/// What a cell is, apart from its value.
struct CellSpec {
  std::string statistic, label;
  int group = kAllStrategies;
  CellUnit unit = CellUnit::kShare;
  bool bootstrap = true;  ///< false: no interval (the scene counts: the sample size)
};

using Sample = std::vector<const CalibrationScene*>;
using Emit = std::function<void(const CellSpec&, double)>;

double Mean(const Sample& s, const std::function<double(const CalibrationScene&)>& f) {
  if (s.empty()) return CalibrationCell::kNone;
  double sum = 0;
  for (const CalibrationScene* x : s) sum += f(*x);
  return sum / static_cast<double>(s.size());
}

/// min, p10, p25, median, p75, p90 and max of `f` over `s`, as `prefix`_min, ...
void EmitQuantiles(const Sample& s, const std::string& prefix, const std::string& label,
                   CellUnit unit, const std::function<double(const CalibrationScene&)>& f,
                   const Emit& emit) {
  static const std::pair<const char*, double> kQuantiles[] = {
      {"min", 0},    {"p10", 0.1}, {"p25", 0.25}, {"median", 0.5},
      {"p75", 0.75}, {"p90", 0.9}, {"max", 1}};
  std::vector<double> values;
  values.reserve(s.size());
  for (const CalibrationScene* x : s) values.push_back(f(*x));
  std::sort(values.begin(), values.end());
  for (const auto& [name, q] : kQuantiles) {
    emit({prefix + "_" + name, label + " " + name, kAllStrategies, unit},
         internal::Quantile(values, q));
  }
}

/// Every cell's statistic on the scenes `s` of one family, in one fixed
/// order: the point estimate and each bootstrap resample go through here.
void ForEachCell(const Sample& s, const Emit& emit) {
  std::array<Sample, kNumStrategyGroups> by;
  for (const CalibrationScene* x : s) {
    by[static_cast<int>(x->strategy)].push_back(x);
    by[kAllStrategies].push_back(x);
  }
  for (int g = 0; g < kNumStrategyGroups; ++g) {
    emit({"scenes", "Scenes", g, CellUnit::kCount, false}, static_cast<double>(by[g].size()));
  }
  for (int g = 0; g < kNumStrategies; ++g) {
    emit({"strategy_mix", "Strategy mix", g, CellUnit::kShare},
         s.empty() ? CalibrationCell::kNone
                   : static_cast<double>(by[g].size()) / static_cast<double>(s.size()));
  }
  for (int a = 0; a < kNumCostAgainst; ++a) {
    const std::string against = Name(static_cast<CostAgainst>(a));
    const std::string label = a == 0 ? "reconstruction" : "true meshes";
    for (int g = 0; g < kNumStrategyGroups; ++g) {
      emit({"production_c_avg_" + against, "Production C_avg, " + label, g, CellUnit::kCm},
           Mean(by[g], [a](const CalibrationScene& x) { return x.production_cost[a]; }));
    }
    for (int g = 0; g < kNumStrategyGroups; ++g) {
      emit({"production_viol_" + against, "Production Viol, " + label, g, CellUnit::kShare},
           Mean(by[g], [a](const CalibrationScene& x) { return x.production_violation[a]; }));
    }
  }
  for (int g = 0; g < kNumStrategyGroups; ++g) {
    int replayed = 0, succeeded = 0;
    for (const CalibrationScene* x : by[g]) {
      if (!x->replay_success) continue;
      ++replayed;
      succeeded += *x->replay_success ? 1 : 0;
    }
    emit({"production_replay_success", "Production replay success", g, CellUnit::kShare},
         replayed > 0 ? static_cast<double>(succeeded) / replayed : CalibrationCell::kNone);
  }
  for (int g = 0; g < kNumStrategyGroups; ++g) {
    emit({"oracle_cov5_reconstructed", "Oracle Cov_5, reconstruction", g, CellUnit::kCov},
         Mean(by[g], [](const CalibrationScene& x) { return x.oracle_cov5 ? 1.0 : 0.0; }));
  }
  const auto gcu = [](const CalibrationScene& x) { return x.gcu; };
  EmitQuantiles(s, "gcu", "GCU", CellUnit::kGcu, gcu, emit);
  emit({"gcu_share_above_0.5", "GCU > 0.5", kAllStrategies, CellUnit::kShare},
       Mean(s, [](const CalibrationScene& x) { return x.gcu > kHighClutterGcu ? 1.0 : 0.0; }));
  EmitQuantiles(
      s, "items", "Items per scene", CellUnit::kCount,
      [](const CalibrationScene& x) { return static_cast<double>(x.items); }, emit);
}

std::string Text(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

std::string TwoDecimals(double v) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(2);
  out << v;
  return out.str();
}

/// The paper's figure, rule and verdict of `c` for a family held against `row`.
void Judge(const PaperRow& row, const PaperFamily& family, const PaperRules& rules,
           CalibrationCell* c) {
  const int g = c->group;
  const bool strategy = g != kAllStrategies;
  std::optional<bool> pass;  // nullopt: no rule
  const double v = c->value;
  if (c->statistic == "scenes") {
    c->paper = strategy ? row.cycles[g] : row.total_cycles();
  } else if (c->statistic == "strategy_mix") {
    c->paper = row.mix(g);
    c->rule = "within ±" + Text(rules.mix_points) + " points";
    pass = std::abs(v - c->paper) <= rules.mix_points / 100;
  } else if (c->statistic == "production_c_avg_reconstructed") {
    c->paper = row.c_avg_cm[g];
    if (strategy && !std::isnan(c->paper)) {
      const double tolerance = std::max(rules.c_avg_relative * c->paper, rules.c_avg_absolute_cm);
      c->rule = "within ±" + TwoDecimals(tolerance) + " cm";
      pass = std::abs(v - c->paper) <= tolerance;
    }
  } else if (c->statistic == "production_viol_reconstructed") {
    c->paper = row.viol_pct[g] / 100;
    if (!strategy) {
      c->rule = "≤ " + Text(family.viol_max_pct) + " %";
      pass = v <= family.viol_max_pct / 100;
    }
  } else if (c->statistic == "production_replay_success" && !strategy) {
    c->rule = "≥ " + Text(100 * rules.replay_success_min) + " %";
    pass = v >= rules.replay_success_min;
  } else if (c->statistic == "oracle_cov5_reconstructed" && strategy) {
    c->rule = "≥ " + Text(rules.oracle_cov5_min);
    pass = v >= rules.oracle_cov5_min;
  } else if (c->statistic == "gcu_min" && !std::isnan(family.gcu_above)) {
    c->rule = "> " + Text(family.gcu_above) + " in every episode";
    pass = v > family.gcu_above;
  }
  if (!pass) return;
  c->verdict = std::isnan(v) ? Verdict::kNoData : (*pass ? Verdict::kPass : Verdict::kFail);
}

void Count(const CalibrationCell& c, VerdictCounts* counts) {
  if (c.verdict == Verdict::kNone) return;
  ++counts->verdicts;
  counts->pass += c.verdict == Verdict::kPass ? 1 : 0;
  counts->fail += c.verdict == Verdict::kFail ? 1 : 0;
  counts->no_data += c.verdict == Verdict::kNoData ? 1 : 0;
}

/// FNV-1a of `s`: a family's bootstrap stream, so that adding a dataset of
/// another family leaves this family's intervals as they were.
uint64_t Fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

/// The rules of the counts CalibrateScenes uses.
OptionChecks CheckCounts(const CalibrateOptions& options) {
  OptionChecks checks;
  checks.Require(options.bootstrap >= 0 && options.bootstrap <= 1000000, "--bootstrap",
                 options.bootstrap, "must be in [0, 1000000]");
  checks.Require(options.threads >= 1, "--threads", options.threads, "must be >= 1");
  return checks;
}

FamilyCalibration CalibrateFamily(const std::string& name, const Sample& scenes,
                                  const PaperProduction& paper, const CalibrateOptions& options) {
  FamilyCalibration f;
  f.family = name;
  f.scenes = static_cast<int>(scenes.size());
  for (const CalibrationScene* s : scenes) {
    if (std::find(f.datasets.begin(), f.datasets.end(), s->dataset) == f.datasets.end()) {
      f.datasets.push_back(s->dataset);
    }
  }
  ForEachCell(scenes, [&f](const CellSpec& spec, double v) {
    CalibrationCell c;
    c.statistic = spec.statistic;
    c.label = spec.label;
    c.group = spec.group;
    c.unit = spec.unit;
    c.value = v;
    f.cells.push_back(c);
  });
  ProgressBar bar("bootstrap " + name, "resamples", static_cast<uint64_t>(options.bootstrap),
                  options.progress && !scenes.empty() && options.bootstrap > 0);
  const std::vector<internal::Interval> intervals = internal::BootstrapIntervals(
      scenes.size(), options.bootstrap, Rng::DeriveSeed(options.seed, Fnv1a(name)), options.threads,
      [&scenes, &bar](const std::vector<size_t>& sample) {
        Sample resampled;
        resampled.reserve(sample.size());
        for (size_t i : sample) resampled.push_back(scenes[i]);
        std::vector<double> values;
        ForEachCell(resampled, [&values](const CellSpec&, double v) { values.push_back(v); });
        if (!sample.empty()) bar.Advance();
        return values;
      });
  bar.Finish();
  size_t i = 0;
  ForEachCell(scenes, [&](const CellSpec& spec, double) {
    if (spec.bootstrap) {
      f.cells[i].ci_low = intervals.at(i).low;
      f.cells[i].ci_high = intervals[i].high;
    }
    ++i;
  });
  const PaperFamily* held = paper.FamilyOf(name);
  if (held == nullptr) return f;
  f.paper = paper.rows.at(held->row);
  for (CalibrationCell& c : f.cells) {
    Judge(*f.paper, *held, paper.rules, &c);
    Count(c, &f.counts);
  }
  return f;
}

}  // namespace

std::vector<CalibrationScene> CalibrationScenes(const Evaluation& evaluation) {
  int production = -1, oracle = -1;
  for (size_t m = 0; m < evaluation.methods.size(); ++m) {
    if (evaluation.methods[m].kind == RowKind::kProduction) production = static_cast<int>(m);
    if (evaluation.methods[m].kind == RowKind::kOracle) oracle = static_cast<int>(m);
  }
  if (production < 0 || oracle < 0 || evaluation.methods[oracle].k != kCov5) {
    throw std::invalid_argument(
        "CalibrationScenes: the evaluation needs its Production row and its Oracle row at K 5");
  }
  const EvaluatedMethod& p = evaluation.methods[production];
  const EvaluatedMethod& o = evaluation.methods[oracle];
  constexpr int kRecon = static_cast<int>(CostAgainst::kReconstructed);
  std::vector<CalibrationScene> out;
  for (size_t i = 0; i < evaluation.scenes.size(); ++i) {
    const EvaluatedScene& e = evaluation.scenes[i];
    CalibrationScene s;
    s.dataset = evaluation.datasets.at(e.dataset);
    s.episode = e.episode;
    s.family = e.family;
    s.strategy = e.strategy;
    s.gcu = e.gcu;
    s.items = e.items;
    for (int g = 0; g < kNumCostAgainst; ++g) {
      s.production_cost[g] = p.scenes[g].at(i).top1_cost;
      s.production_violation[g] = p.scenes[g][i].top1_violation;
    }
    s.oracle_cov5 = o.scenes[kRecon].at(i).covered(kCov5);
    s.replay_success = p.scenes[kRecon][i].replay_top1;
    out.push_back(s);
  }
  return out;
}

OptionChecks CheckCalibrateOptions(const CalibrateOptions& options) {
  namespace fs = std::filesystem;
  OptionChecks checks;
  checks.Require(!options.data_dirs.empty(), "--data", "(none)", "give at least one dataset");
  checks.Include(CheckCounts(options));
  std::set<std::string> seen;
  for (const std::string& dir : options.data_dirs) {
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(dir, ec);
    checks.Require(seen.insert(ec ? dir : canonical.string()).second, "--data", dir,
                   "is given twice (its scenes would count twice)");
  }
  return checks;
}

Calibration CalibrateScenes(std::vector<CalibrationScene> scenes,
                            const std::vector<std::string>& datasets, const PaperProduction& paper,
                            const CalibrateOptions& options) {
  CheckCounts(options).ThrowInputErrorIfAny(kCommandLine);
  Calibration out;
  out.paper_file = paper.file;
  out.bootstrap = options.bootstrap;
  out.seed = options.seed;
  out.datasets = datasets;
  out.rules = paper.rules;
  out.scenes = std::move(scenes);
  std::vector<std::string> names;
  std::vector<Sample> samples;
  for (const CalibrationScene& s : out.scenes) {
    auto it = std::find(names.begin(), names.end(), s.family);
    if (it == names.end()) {
      names.push_back(s.family);
      samples.emplace_back();
      it = names.end() - 1;
    }
    samples[it - names.begin()].push_back(&s);
  }
  for (size_t f = 0; f < names.size(); ++f) {
    out.families.push_back(CalibrateFamily(names[f], samples[f], paper, options));
    const VerdictCounts& c = out.families.back().counts;
    out.counts.verdicts += c.verdicts;
    out.counts.pass += c.pass;
    out.counts.fail += c.fail;
    out.counts.no_data += c.no_data;
  }
  for (const PaperFamily& f : paper.families) {
    if (std::find(names.begin(), names.end(), f.family) == names.end()) {
      out.families_without_data.push_back(f.family);
    }
  }
  return out;
}

Calibration Calibrate(const CalibrateOptions& options, const PaperProduction& paper) {
  CheckCalibrateOptions(options).ThrowInputErrorIfAny(kCommandLine);
  EvaluateOptions e;
  e.data_dirs = options.data_dirs;
  e.k = kCov5;
  e.threads = options.threads;
  e.gallery = 0;
  e.production = e.oracle = true;
  e.oracle_candidates = 0;  // Cov_5 needs the Oracle's top 5 only
  e.progress = options.progress;
  e.allow_mixed_versions = options.allow_mixed_versions;
  const Evaluation evaluation = Evaluate(e, {}, {});
  return CalibrateScenes(CalibrationScenes(evaluation), evaluation.datasets, paper, options);
}

const CalibrationCell* FindCell(const FamilyCalibration& family, const std::string& statistic,
                                int group) {
  for (const CalibrationCell& c : family.cells) {
    if (c.statistic == statistic && c.group == group) return &c;
  }
  return nullptr;
}

}  // namespace stowsim::eval
