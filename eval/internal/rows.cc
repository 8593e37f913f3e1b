#include "eval/internal/rows.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <map>

#include "generator/affordances.h"

namespace stowsim::eval::internal {

using io::Affordance;
using io::Episode;

EvaluatedMethod BuiltInRow(RowKind kind, int k, int oracle_candidates) {
  assert(kind != RowKind::kFile);
  EvaluatedMethod m;
  m.name = Name(kind);
  m.kind = kind;
  if (kind == RowKind::kProduction) {
    m.k = 1;
    m.candidates = 1;
    m.source = "built in: the episode's executed critical pose";
    m.inputs = "executed critical pose (from the dataset)";
  } else {
    m.k = k;
    m.candidates = oracle_candidates;
    m.source =
        "built in: the true affordance set of the episode's strategy (lowest cost first; "
        "candidates round-robin over modes)";
    m.inputs = "true affordance set (simulator)";
  }
  return m;
}

void DescribeFileRow(const std::vector<const io::PredictionFile*>& files, EvaluatedMethod* row) {
  std::vector<std::string> texts;
  double weighted_ms = 0, episodes = 0;
  for (const io::PredictionFile* f : files) {
    if (!f->inputs.empty() && std::find(texts.begin(), texts.end(), f->inputs) == texts.end()) {
      texts.push_back(f->inputs);
    }
    if (!std::isnan(f->inference_ms)) {
      weighted_ms += f->inference_ms * static_cast<double>(f->episodes.size());
      episodes += static_cast<double>(f->episodes.size());
    }
  }
  row->inputs.clear();
  for (const std::string& t : texts) row->inputs += (row->inputs.empty() ? "" : "; ") + t;
  row->inference_ms =
      episodes > 0 ? weighted_ms / episodes : std::numeric_limits<double>::quiet_NaN();
}

MethodPlacements ProductionPlacements(const Episode& ep) {
  MethodPlacements m;
  m.top_k = {ep.critical().placement};
  m.candidates = m.top_k;
  return m;
}

MethodPlacements OraclePlacements(const Episode& ep, int k, int max_candidates) {
  const std::vector<int> lines = generator::LinesByCost(ep.affordances, ep.strategy);
  const auto placement = [&ep](int i) { return generator::PlacementOf(ep.affordances[i]); };
  MethodPlacements m;
  for (int i = 0; i < std::min<int>(k, static_cast<int>(lines.size())); ++i) {
    m.top_k.push_back(placement(lines[i]));
  }
  // Modes in ascending label, noise (-1) last; each in ascending cost.
  std::map<int, std::vector<int>> modes;
  for (int i : lines) {
    const int mode = ep.affordances[i].mode;
    modes[mode < 0 ? std::numeric_limits<int>::max() : mode].push_back(i);
  }
  for (size_t round = 0; static_cast<int>(m.candidates.size()) < max_candidates; ++round) {
    bool any = false;
    for (const auto& [mode, members] : modes) {
      if (round >= members.size()) continue;
      any = true;
      if (static_cast<int>(m.candidates.size()) < max_candidates) {
        m.candidates.push_back(placement(members[round]));
      }
    }
    if (!any) break;
  }
  return m;
}

MethodPlacements FilePlacements(const io::EpisodePrediction* p) {
  MethodPlacements m;
  if (p == nullptr) {
    m.missing = true;
    return m;
  }
  for (const io::PredictedPlacement& q : p->top_k) m.top_k.push_back(q.placement);
  for (const io::PredictedPlacement& q : p->candidates) m.candidates.push_back(q.placement);
  return m;
}

}  // namespace stowsim::eval::internal
