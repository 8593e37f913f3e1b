#include "eval/internal/scoring.h"

#include <algorithm>

#include "generator/perceive.h"
#include "validator/replay.h"
#include "validator/scene_geometry.h"
#include "validator/static_cost.h"

namespace stowsim::eval::internal {
namespace {

validator::RankedCost Score(const validator::CostField& field, const BladeSpec& blade,
                            const BladePlacement& placement, validator::Strategy strategy) {
  const validator::CostBreakdown b = validator::EvaluateCost(field, blade, placement, strategy);
  return {b.total, b.violation};
}

MethodPlacements PlacementsOf(const ScoredRow& row, const io::Episode& ep,
                              const EvaluateOptions& options) {
  switch (row.kind) {
    case RowKind::kProduction:
      return ProductionPlacements(ep);
    case RowKind::kOracle:
      return OraclePlacements(ep, options.k, options.oracle_candidates);
    case RowKind::kFile:
      break;
  }
  const io::EpisodePrediction* pred = nullptr;
  if (row.predictions != nullptr) {
    const auto it = row.predictions->find(ep.index);
    if (it != row.predictions->end()) pred = it->second;
  }
  return FilePlacements(pred);
}

}  // namespace

RowReplay ReplayRow(const ScoredRow& row, const MethodPlacements& p, const io::Episode& ep,
                    const EpisodeKey& key, const validator::CostField& true_field,
                    const BladeSpec& blade, const EvaluateOptions& options) {
  RowReplay r;
  if (row.kind == RowKind::kProduction && ep.replay) {
    r.top1 = r.best_of = ep.replay->success();  // K = 1: best-of is the top-1
  }
  if (const auto mr = options.replay.find(row.name); mr != options.replay.end()) {
    if (const auto er = mr->second.find(key); er != mr->second.end()) {
      r.top1 = er->second.top1;
      r.best_of = er->second.best_of_5;
    }
  }
  if (!options.replay_config || row.kind == RowKind::kProduction || p.missing || r.top1) return r;
  const std::string context = "episode " + std::to_string(ep.index);
  for (size_t b = 0; b < std::min<size_t>(kReplayTopK, p.top_k.size()); ++b) {
    const std::vector<validator::TrajectoryStep> steps = validator::ExpandTrajectory(
        ep.strategy, p.top_k[b], true_field, ep.scene.pod, blade, context);
    r.replayed.push_back(
        validator::Replay(ep.scene, blade, steps, *options.replay_config, context).success());
  }
  if (!r.replayed.empty()) {
    r.top1 = *r.replayed[0];
    r.best_of = false;
    for (const auto& v : r.replayed) r.best_of = *r.best_of || *v;
  }
  return r;
}

EpisodeResult ScoreEpisode(const io::Episode& ep, const EpisodeKey& key,
                           const std::vector<ScoredRow>& rows, int gallery_row,
                           const BladeSpec& blade, const EvaluateOptions& options) {
  const std::array<validator::CostField, kNumCostAgainst> fields = {
      validator::CostField(generator::CostGeometryFromPerception(*ep.perception, ep.scene.pod)),
      validator::CostField(validator::CostGeometryFromScene(ep.scene))};
  EpisodeResult r;
  r.methods.resize(rows.size());
  for (size_t m = 0; m < rows.size(); ++m) {
    const MethodPlacements p = PlacementsOf(rows[m], ep, options);
    const RowReplay replay = ReplayRow(
        rows[m], p, ep, key, fields[static_cast<int>(CostAgainst::kTrue)], blade, options);
    for (int g = 0; g < kNumCostAgainst; ++g) {
      validator::SceneInput in;
      in.strategy = ep.strategy;
      in.missing = p.missing;
      in.replay_top1 = replay.top1;
      in.replay_best_of_5 = replay.best_of;
      for (const BladePlacement& q : p.top_k) {
        in.top_k.push_back(Score(fields[g], blade, q, ep.strategy));
      }
      for (const BladePlacement& q : p.candidates) {
        in.candidate_tips_B.push_back(q.TipInB());
        in.candidate_valid.push_back(Score(fields[g], blade, q, ep.strategy).cost <
                                     validator::kValidCost);
      }
      r.methods[m][g] = validator::ComputeSceneMetrics(in);
      if (static_cast<int>(m) != gallery_row) continue;
      r.gallery_blades.resize(std::min<size_t>(kGalleryBlades, p.top_k.size()));
      for (size_t b = 0; b < r.gallery_blades.size(); ++b) {
        r.gallery_blades[b].placement = p.top_k[b];
        r.gallery_blades[b].cost[g] = in.top_k[b].cost;
        r.gallery_blades[b].replay_success = b < replay.replayed.size()
                                                 ? replay.replayed[b]
                                                 : (b == 0 ? replay.top1 : std::optional<bool>());
      }
    }
  }
  return r;
}

}  // namespace stowsim::eval::internal
