#include "eval/evaluation.h"

#include <cmath>
#include <stdexcept>

#include "core/rng.h"
#include "eval/internal/bootstrap.h"

namespace stowsim::eval {

validator::MetricsTable TabulateSplit(const Evaluation& evaluation, int method, int split,
                                      CostAgainst against) {
  const std::vector<validator::SceneMetrics>& all =
      evaluation.methods.at(method).scenes[static_cast<int>(against)];
  std::vector<validator::SceneMetrics> scenes;
  for (int i : evaluation.splits.at(split).scenes) scenes.push_back(all.at(i));
  return validator::Tabulate(scenes);
}

namespace {

/// The statistics of SummaryIntervals, in one fixed order, for the bootstrap.
void AppendSummary(const validator::MetricsSummary& s, std::vector<double>* out) {
  out->insert(out->end(), {s.c_avg, s.viol, s.sigma_tip_cm, s.modes, s.valid_fraction,
                           s.replay_top1, s.replay_best_of_5});
  out->insert(out->end(), s.cov.begin(), s.cov.end());
}

SummaryIntervals TakeSummary(const std::vector<Interval>& all, size_t* at) {
  SummaryIntervals s;
  for (Interval* i : {&s.c_avg, &s.viol, &s.sigma_tip_cm, &s.modes, &s.valid_fraction,
                      &s.replay_top1, &s.replay_best_of_5}) {
    *i = all.at((*at)++);
  }
  for (Interval& c : s.cov) c = all.at((*at)++);
  return s;
}

}  // namespace

void AddBootstrapIntervals(Evaluation* e, int resamples, uint64_t seed, int threads) {
  e->intervals.clear();
  e->bootstrap = resamples;
  e->bootstrap_seed = seed;
  if (resamples <= 0) return;
  e->intervals.resize(e->splits.size());
  for (size_t s = 0; s < e->splits.size(); ++s) {
    const std::vector<int>& scenes = e->splits[s].scenes;
    for (int g = 0; g < kNumCostAgainst; ++g) {
      const auto statistics = [&](const std::vector<size_t>& draw) {
        std::vector<double> out;
        for (const EvaluatedMethod& m : e->methods) {
          const std::vector<validator::SceneMetrics>& all = m.scenes[g];
          std::vector<validator::SceneMetrics> sample;
          sample.reserve(draw.size());
          for (size_t i : draw) sample.push_back(all.at(scenes.at(i)));
          const validator::MetricsTable t = validator::Tabulate(sample);
          for (int c = 0; c <= validator::kNumStrategies; ++c) {
            const validator::MetricsSummary& sum =
                c < validator::kNumStrategies ? t.by_strategy[c] : t.overall;
            AppendSummary(sum, &out);  // NaN where undefined (validator::Summarize)
          }
        }
        return out;
      };
      const uint64_t stream = Rng::DeriveSeed(Rng::DeriveSeed(seed, s), static_cast<uint64_t>(g));
      const std::vector<Interval> all =
          internal::BootstrapIntervals(scenes.size(), resamples, stream, threads, statistics);
      size_t at = 0;
      for (size_t m = 0; m < e->methods.size(); ++m) {
        TableIntervals t;
        for (SummaryIntervals& by : t.by_strategy) by = TakeSummary(all, &at);
        t.overall = TakeSummary(all, &at);
        e->intervals[s][g].push_back(t);
      }
    }
  }
}

const TableIntervals* IntervalsOf(const Evaluation& e, int method, int split, CostAgainst against) {
  if (e.intervals.empty()) return nullptr;
  return &e.intervals.at(split)[static_cast<int>(against)].at(method);
}

double VoxelIoU(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  if (a.size() != b.size()) {
    throw std::invalid_argument("VoxelIoU: grids of " + std::to_string(a.size()) + " and " +
                                std::to_string(b.size()) + " voxels");
  }
  size_t both = 0, either = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const bool x = a[i] != 0, y = b[i] != 0;
    both += x && y;
    either += x || y;
  }
  return either == 0 ? 1.0 : static_cast<double>(both) / static_cast<double>(either);
}

OccupancySummary SummarizeOccupancy(const Evaluation& evaluation, int method, int split) {
  const EvaluatedMethod& m = evaluation.methods.at(method);
  OccupancySummary out;
  double gt = 0, teacher = 0;
  for (int i : evaluation.splits.at(split).scenes) {
    if (!m.iou_gt.empty() && !std::isnan(m.iou_gt.at(i))) {
      gt += m.iou_gt[i];
      ++out.gt_scenes;
    }
    if (!m.iou_teacher.empty() && !std::isnan(m.iou_teacher.at(i))) {
      teacher += m.iou_teacher[i];
      ++out.teacher_scenes;
    }
  }
  if (out.gt_scenes > 0) out.iou_gt = gt / out.gt_scenes;
  if (out.teacher_scenes > 0) out.iou_teacher = teacher / out.teacher_scenes;
  return out;
}

}  // namespace stowsim::eval
