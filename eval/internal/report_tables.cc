#include "eval/internal/report_tables.h"

#include <algorithm>
#include <cmath>

namespace stowsim::eval::internal {

using validator::kMaxCoverageK;
using validator::kNumStrategies;
using validator::MetricsSummary;
using validator::MetricsTable;
using validator::Strategy;

const char* const kColumnNames[kNumStrategies + 1] = {"Direct", "Corner", "Wall", "All"};

const MetricsSummary& Column(const MetricsTable& t, int c) {
  return c < kNumStrategies ? t.by_strategy[c] : t.overall;
}

std::vector<std::pair<std::string, int>> StrategyGroups(const Evaluation& e, int split, int span) {
  std::vector<std::pair<std::string, int>> groups = {{"", 1}};
  std::array<int, kNumStrategies + 1> counts{};
  for (int i : e.splits[split].scenes) {
    ++counts[static_cast<int>(e.scenes[i].strategy)];
    ++counts[kNumStrategies];
  }
  for (int c = 0; c <= kNumStrategies; ++c) {
    std::string label = kColumnNames[c];
    if (c == static_cast<int>(Strategy::kWall)) label += "†";
    groups.push_back({label + " (" + std::to_string(counts[c]) + ")", span});
  }
  return groups;
}

bool AnyReplay(const Evaluation& e, int split) {
  for (size_t m = 0; m < e.methods.size(); ++m) {
    for (int g = 0; g < kNumCostAgainst; ++g) {
      if (TabulateSplit(e, static_cast<int>(m), split, static_cast<CostAgainst>(g))
              .overall.replay_scenes > 0)
        return true;
    }
  }
  return false;
}

std::string CovCell(const EvaluatedMethod& m, const MetricsSummary& s, int k) {
  return m.k < k ? "—" : Fixed(s.cov_k(k));
}

std::string WithInterval(const std::string& cell, const Interval* interval, int digits) {
  if (!interval || std::isnan(interval->low) || cell == "—") return cell;
  return cell + " [" + Fixed(interval->low, digits) + ", " + Fixed(interval->high, digits) + "]";
}

const SummaryIntervals* ColumnIntervals(const TableIntervals* t, int c) {
  if (!t) return nullptr;
  return c < kNumStrategies ? &t->by_strategy[c] : &t->overall;
}

Table MethodsTable(const Evaluation& e) {
  Table t;
  t.columns = {"Method", "Input → output", "K", "Candidates", "Inference (ms / scene)"};
  for (const EvaluatedMethod& m : e.methods) {
    t.rows.push_back({m.name, m.inputs.empty() ? "—" : m.inputs, std::to_string(m.k),
                      std::to_string(m.candidates), Fixed(m.inference_ms, 1)});
  }
  return t;
}

Table MainTable(const Evaluation& e, int split, CostAgainst against, bool intervals) {
  Table t;
  t.groups = StrategyGroups(e, split, 3);
  t.columns = {"Method"};
  for (int c = 0; c <= kNumStrategies; ++c) {
    t.columns.insert(t.columns.end(), {"C_avg↓", "Viol↓", "Cov_5↑"});
  }
  const bool replay = AnyReplay(e, split);
  if (replay) {
    t.groups.push_back({"Replay (All)", 2});
    t.columns.insert(t.columns.end(), {"top-1↑", "best-of-5↑"});
  }
  for (size_t m = 0; m < e.methods.size(); ++m) {
    const MetricsTable mt = TabulateSplit(e, static_cast<int>(m), split, against);
    const TableIntervals* ti =
        intervals ? IntervalsOf(e, static_cast<int>(m), split, against) : nullptr;
    std::vector<std::string> row = {e.methods[m].name};
    for (int c = 0; c <= kNumStrategies; ++c) {
      const MetricsSummary& s = Column(mt, c);
      const SummaryIntervals* i = ColumnIntervals(ti, c);
      row.push_back(WithInterval(Fixed(s.c_avg), i ? &i->c_avg : nullptr));
      row.push_back(
          WithInterval(s.scenes ? Fixed(s.viol) + " (" + std::to_string(s.violations) + ")" : "—",
                       i ? &i->viol : nullptr));
      row.push_back(WithInterval(CovCell(e.methods[m], s, kHeadlineK),
                                 i ? &i->cov[kHeadlineK - 1] : nullptr));
    }
    if (replay) {
      const SummaryIntervals* i = ColumnIntervals(ti, kNumStrategies);
      row.push_back(WithInterval(Fixed(mt.overall.replay_top1), i ? &i->replay_top1 : nullptr));
      row.push_back(
          WithInterval(Fixed(mt.overall.replay_best_of_5), i ? &i->replay_best_of_5 : nullptr));
    }
    t.rows.push_back(row);
  }
  return t;
}

Table MultimodalTable(const Evaluation& e, int split, CostAgainst against) {
  Table t;
  t.groups = StrategyGroups(e, split, 3);
  t.columns = {"Method"};
  for (int c = 0; c <= kNumStrategies; ++c)
    t.columns.insert(t.columns.end(), {"σ_tip↑", "N_m↑", "Cov↑"});
  for (size_t m = 0; m < e.methods.size(); ++m) {
    const MetricsTable mt = TabulateSplit(e, static_cast<int>(m), split, against);
    const TableIntervals* ti = IntervalsOf(e, static_cast<int>(m), split, against);
    std::vector<std::string> row = {e.methods[m].name};
    for (int c = 0; c <= kNumStrategies; ++c) {
      const MetricsSummary& s = Column(mt, c);
      const SummaryIntervals* i = ColumnIntervals(ti, c);
      row.insert(row.end(),
                 {WithInterval(Fixed(s.sigma_tip_cm, 1), i ? &i->sigma_tip_cm : nullptr, 1),
                  WithInterval(Fixed(s.modes, 1), i ? &i->modes : nullptr, 1),
                  WithInterval(Fixed(s.valid_fraction), i ? &i->valid_fraction : nullptr)});
    }
    t.rows.push_back(row);
  }
  return t;
}

Table GapTable(const Evaluation& e, int split) {
  Table t;
  t.groups = StrategyGroups(e, split, 3);
  t.columns = {"Method"};
  for (int c = 0; c <= kNumStrategies; ++c)
    t.columns.insert(t.columns.end(), {"ΔC_avg", "ΔViol", "ΔCov_5"});
  for (size_t m = 0; m < e.methods.size(); ++m) {
    const MetricsTable r =
        TabulateSplit(e, static_cast<int>(m), split, CostAgainst::kReconstructed);
    const MetricsTable g = TabulateSplit(e, static_cast<int>(m), split, CostAgainst::kTrue);
    std::vector<std::string> row = {e.methods[m].name};
    for (int c = 0; c <= kNumStrategies; ++c) {
      const MetricsSummary &a = Column(r, c), &b = Column(g, c);
      row.push_back(Signed(a.c_avg - b.c_avg));
      row.push_back(Signed(a.viol - b.viol));
      row.push_back(
          e.methods[m].k < kHeadlineK ? "—" : Signed(a.cov_k(kHeadlineK) - b.cov_k(kHeadlineK)));
    }
    t.rows.push_back(row);
  }
  return t;
}

Table CovKTable(const Evaluation& e, int split, CostAgainst against) {
  Table t;
  t.columns = {"Method"};
  for (int k = 1; k <= kMaxCoverageK; ++k) t.columns.push_back("Cov_" + std::to_string(k));
  for (size_t m = 0; m < e.methods.size(); ++m) {
    const MetricsTable mt = TabulateSplit(e, static_cast<int>(m), split, against);
    const TableIntervals* ti = IntervalsOf(e, static_cast<int>(m), split, against);
    std::vector<std::string> row = {e.methods[m].name};
    for (int k = 1; k <= kMaxCoverageK; ++k) {
      row.push_back(WithInterval(CovCell(e.methods[m], mt.overall, k),
                                 ti ? &ti->overall.cov[k - 1] : nullptr));
    }
    t.rows.push_back(row);
  }
  return t;
}

bool AnyOccupancy(const Evaluation& e) {
  for (const EvaluatedMethod& m : e.methods) {
    if (!m.iou_gt.empty()) return true;
  }
  return false;
}

std::vector<int> DistillationSplits(const Evaluation& e) {
  std::vector<int> splits;
  for (size_t s = 0; s < e.splits.size(); ++s) {
    if (e.splits[s].name == "main" || e.splits[s].name == "shifted") {
      splits.push_back(static_cast<int>(s));
    }
  }
  return splits;
}

Table DistillationTable(const Evaluation& e, int split) {
  Table t;
  t.columns = {"Method", "Teacher", "IoU vs GT↑", "IoU vs teacher↑", "N_m↑", "σ_tip (cm)↑"};
  const auto groups = StrategyGroups(e, split, 1);  // "", "Direct (n)", ..., "All (n)"
  for (int c = 0; c < kNumStrategies; ++c)
    t.columns.push_back("Cov_5 " + groups[1 + c].first + "↑");
  t.columns.push_back("Inference (ms / scene)");
  for (size_t m = 0; m < e.methods.size(); ++m) {
    const EvaluatedMethod& method = e.methods[m];
    if (method.iou_gt.empty()) continue;
    const OccupancySummary o = SummarizeOccupancy(e, static_cast<int>(m), split);
    const MetricsTable mt =
        TabulateSplit(e, static_cast<int>(m), split, CostAgainst::kReconstructed);
    const TableIntervals* ti =
        IntervalsOf(e, static_cast<int>(m), split, CostAgainst::kReconstructed);
    const SummaryIntervals* all = ColumnIntervals(ti, kNumStrategies);
    std::vector<std::string> row = {
        method.name,
        method.teacher.empty() ? "—" : method.teacher,
        Fixed(o.iou_gt, 3),
        Fixed(o.iou_teacher, 3),
        WithInterval(Fixed(mt.overall.modes, 1), all ? &all->modes : nullptr, 1),
        WithInterval(Fixed(mt.overall.sigma_tip_cm, 1), all ? &all->sigma_tip_cm : nullptr, 1)};
    for (int c = 0; c < kNumStrategies; ++c) {
      const SummaryIntervals* i = ColumnIntervals(ti, c);
      row.push_back(WithInterval(CovCell(method, Column(mt, c), kHeadlineK),
                                 i ? &i->cov[kHeadlineK - 1] : nullptr));
    }
    row.push_back(Fixed(method.inference_ms, 1));
    t.rows.push_back(row);
  }
  return t;
}

std::vector<std::string> DistillationNotes(const Evaluation& e) {
  std::vector<std::string> notes;
  for (const EvaluatedMethod& m : e.methods) {
    if (m.iou_gt.empty() || m.teacher.empty()) continue;
    const auto t = std::find_if(e.methods.begin(), e.methods.end(),
                                [&m](const EvaluatedMethod& x) { return x.name == m.teacher; });
    if (t == e.methods.end()) {
      notes.push_back(m.name + ": its teacher " + m.teacher +
                      " was not evaluated (no prediction file of method \"" + m.teacher +
                      "\" was given), so IoU vs teacher is —; evaluate with " + m.teacher +
                      "'s prediction files, with blade_occupancy, to compare");
    } else if (t->iou_gt.empty()) {
      notes.push_back(m.name + ": its teacher " + m.teacher + " gives no blade occupancy (" +
                      t->source + "), so IoU vs teacher is —");
    }
  }
  return notes;
}

std::vector<std::string> DistillationSplitNotes(const Evaluation& e, int split) {
  std::vector<std::string> notes;
  const int n = static_cast<int>(e.splits.at(split).scenes.size());
  for (size_t m = 0; m < e.methods.size(); ++m) {
    const EvaluatedMethod& method = e.methods[m];
    if (method.iou_gt.empty()) continue;
    const OccupancySummary o = SummarizeOccupancy(e, static_cast<int>(m), split);
    const std::string of = " of " + std::to_string(n) + " scenes";
    if (o.gt_scenes < n) {
      notes.push_back(method.name + ": IoU vs GT over " + std::to_string(o.gt_scenes) + of +
                      " (the others' prediction files have no blade_occupancy)");
    }
    if (!method.iou_teacher.empty() && o.teacher_scenes < n) {
      notes.push_back(method.name + ": IoU vs teacher over " + std::to_string(o.teacher_scenes) +
                      of + " (the scenes where both it and " + method.teacher + " give occupancy)");
    }
  }
  return notes;
}

}  // namespace stowsim::eval::internal
