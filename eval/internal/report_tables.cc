#include "eval/internal/report_tables.h"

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

Table MethodsTable(const Evaluation& e) {
  Table t;
  t.columns = {"Method", "Input → output", "K", "Candidates", "Inference (ms / scene)"};
  for (const EvaluatedMethod& m : e.methods) {
    t.rows.push_back({m.name, m.inputs.empty() ? "—" : m.inputs, std::to_string(m.k),
                      std::to_string(m.candidates), Fixed(m.inference_ms, 1)});
  }
  return t;
}

Table MainTable(const Evaluation& e, int split, CostAgainst against) {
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
    std::vector<std::string> row = {e.methods[m].name};
    for (int c = 0; c <= kNumStrategies; ++c) {
      const MetricsSummary& s = Column(mt, c);
      row.push_back(Fixed(s.c_avg));
      row.push_back(s.scenes ? Fixed(s.viol) + " (" + std::to_string(s.violations) + ")" : "—");
      row.push_back(CovCell(e.methods[m], s, kHeadlineK));
    }
    if (replay) {
      row.push_back(Fixed(mt.overall.replay_top1));
      row.push_back(Fixed(mt.overall.replay_best_of_5));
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
    std::vector<std::string> row = {e.methods[m].name};
    for (int c = 0; c <= kNumStrategies; ++c) {
      const MetricsSummary& s = Column(mt, c);
      row.insert(row.end(), {Fixed(s.sigma_tip_cm, 1), Fixed(s.modes, 1), Fixed(s.valid_fraction)});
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
    std::vector<std::string> row = {e.methods[m].name};
    for (int k = 1; k <= kMaxCoverageK; ++k) row.push_back(CovCell(e.methods[m], mt.overall, k));
    t.rows.push_back(row);
  }
  return t;
}

}  // namespace stowsim::eval::internal
