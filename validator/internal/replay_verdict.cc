#include "validator/internal/replay_verdict.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace stowsim::validator::internal {

using Eigen::Vector3d;

std::string FormatNumbers(const char* format, double a, double b, double c) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

void FailureLog::Report(const Finding& finding, double time, int step) {
  if (time < first_.time) first_ = {finding.verdict, time, step, finding.detail};
}

void RecordFailure(const ReplayFailure& failure, const std::vector<TrajectoryStep>& trajectory,
                   ReplayResult* result) {
  result->verdict = failure.verdict;
  result->failed_step = failure.step;
  result->failure_time = failure.time;
  result->detail = "step " + std::to_string(failure.step) + " (" +
                   Name(trajectory[failure.step].primitive) + "): " + failure.detail;
}

std::optional<ReplayFailure> CheckWorkspace(const std::vector<TrajectoryStep>& trajectory,
                                            const PodGeometry& pod, double stroke) {
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const Vector3d p_BP = trajectory[i].placement.X_BP.translation();
    const bool inside = p_BP.x() >= -0.5 && p_BP.x() <= pod.depth + 0.1 &&
                        std::abs(p_BP.y()) <= pod.width / 2 + 0.2 && p_BP.z() >= -0.1 &&
                        p_BP.z() <= pod.height + 0.2;
    const double b = trajectory[i].placement.extension;
    const int step = static_cast<int>(i);
    const ReplayVerdict verdict = ReplayVerdict::kInsufficientReach;
    if (b > stroke + 1e-9) {
      return ReplayFailure{verdict, 0, step,
                           FormatNumbers("extension %.1f cm exceeds the blade's stroke %.1f cm",
                                         100 * b, 100 * stroke)};
    }
    if (!inside) {
      return ReplayFailure{
          verdict, 0, step,
          FormatNumbers(
              "blade root (%.3f, %.3f, %.3f) m is outside the workspace in front of the pod",
              p_BP.x(), p_BP.y(), p_BP.z())};
    }
  }
  return std::nullopt;
}

std::optional<Finding> JudgeItemForce(int index, const std::string& family, double force,
                                      const ReplayConfig& config) {
  if (!(force > config.item_damage_force)) return std::nullopt;
  return Finding{
      ReplayVerdict::kItemDamageForce,
      "item " + std::to_string(index) + " (" + family + ")" +
          FormatNumbers(": blade contact force %.1f N > %.1f N", force, config.item_damage_force)};
}

std::optional<Finding> JudgeWallDeflection(WallFace face, double by_blade, double by_items,
                                           const ReplayConfig& config) {
  const bool back = face == WallFace::kBack;
  const double limit = back ? config.back_push_through : config.lateral_deflection;
  const double item_limit = back ? config.item_back_push_through : config.item_lateral_deflection;
  if (!(by_blade > limit || by_items > item_limit)) return std::nullopt;
  const bool blade_did = by_blade > limit;
  return Finding{back ? ReplayVerdict::kBackWallPushThrough : ReplayVerdict::kLateralWallCollision,
                 std::string(Name(face)) +
                     FormatNumbers(" wall deflected %.1f mm > %.1f mm",
                                   1000 * (blade_did ? by_blade : by_items),
                                   1000 * (blade_did ? limit : item_limit)) +
                     (blade_did ? " by the blade" : " by items the blade pushed")};
}

std::optional<Finding> JudgeItemMotion(int index, const std::string& family,
                                       const Eigen::Isometry3d& X_BI_start,
                                       const Eigen::Isometry3d& X_BI_end, const PodGeometry& pod,
                                       const ReplayConfig& config, ItemReplay* item) {
  item->displacement = (X_BI_end.translation() - X_BI_start.translation()).norm();
  const Vector3d z_start = X_BI_start.linear().col(2), z_end = X_BI_end.linear().col(2);
  item->tilt = std::acos(std::clamp(z_start.dot(z_end), -1.0, 1.0));
  item->toppled = item->tilt > config.topple_deg * M_PI / 180;
  const double margin = config.ejected_margin;
  const Vector3d p_BI = X_BI_end.translation();
  const bool outside = p_BI.x() < -margin || p_BI.x() > pod.depth + margin ||
                       std::abs(p_BI.y()) > pod.width / 2 + margin || p_BI.z() < -margin ||
                       p_BI.z() > pod.height + margin;
  const bool was_outside = X_BI_start.translation().x() < -margin;
  item->ejected = outside && !was_outside;
  if (!item->ejected) return std::nullopt;
  return Finding{ReplayVerdict::kItemEjected,
                 "item " + std::to_string(index) + " (" + family + ")" +
                     FormatNumbers(" pushed out of the pod to (%.3f, %.3f, %.3f) m", p_BI.x(),
                                   p_BI.y(), p_BI.z())};
}

bool ReachedExtension(double achieved, double commanded, const ReplayConfig& config) {
  return achieved >= commanded - config.reach_tolerance;
}

std::optional<Finding> JudgeReach(double achieved, double commanded, bool force_limited,
                                  int num_items, double tip_x, double mean_item_x,
                                  const ReplayConfig& config) {
  if (force_limited) return std::nullopt;
  if (!ReachedExtension(achieved, commanded, config)) {
    return Finding{ReplayVerdict::kInsufficientReach,
                   FormatNumbers("extension %.1f cm of the commanded %.1f cm", 100 * achieved,
                                 100 * commanded)};
  }
  if (num_items > 0 && tip_x < mean_item_x - config.reach_tolerance) {
    return Finding{ReplayVerdict::kInsufficientReach,
                   FormatNumbers("blade tip at x = %.1f cm, short of the mean item depth %.1f cm",
                                 100 * tip_x, 100 * mean_item_x)};
  }
  return std::nullopt;
}

Finding StalledAtForceLimit(Primitive primitive, double force, double miss) {
  return {ReplayVerdict::kBlocked,
          std::string(Name(primitive)) +
              FormatNumbers(" stalled at the force limit (%.1f N on the blade), %.1f cm short of "
                            "its target",
                            force, 100 * miss)};
}

Finding StoppedShort(Primitive primitive, double miss, double force) {
  return {ReplayVerdict::kBlocked,
          std::string(Name(primitive)) +
              FormatNumbers(" stopped %.1f cm short of its target with %.1f N on the blade",
                            100 * miss, force)};
}

}  // namespace stowsim::validator::internal
