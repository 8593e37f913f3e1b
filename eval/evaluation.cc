#include "eval/evaluation.h"

#include <cmath>
#include <stdexcept>

namespace stowsim::eval {

validator::MetricsTable TabulateSplit(const Evaluation& evaluation, int method, int split,
                                      CostAgainst against) {
  const std::vector<validator::SceneMetrics>& all =
      evaluation.methods.at(method).scenes[static_cast<int>(against)];
  std::vector<validator::SceneMetrics> scenes;
  for (int i : evaluation.splits.at(split).scenes) scenes.push_back(all.at(i));
  return validator::Tabulate(scenes);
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
