#pragma once
/// @file The verdict logic of a replay (validator/replay.h, docs/replay.md):
/// what counts as a failure, in which words, and which failure the replay
/// reports (the earliest). The physics loop measures; these functions judge.
/// Bin frame B, SI units (messages in cm, mm and N).

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/pod_geometry.h"
#include "validator/replay.h"

namespace stowsim::validator::internal {

/// A failure one judge found: the verdict and what happened, in words.
struct Finding {
  ReplayVerdict verdict = ReplayVerdict::kSuccess;
  std::string detail;
};

/// A finding at a time during a trajectory step.
struct ReplayFailure {
  ReplayVerdict verdict = ReplayVerdict::kSuccess;
  double time = std::numeric_limits<double>::infinity();  ///< s into the replay
  int step = -1;                                          ///< trajectory index
  std::string detail;
};

/// Keeps the earliest failure reported; among failures at the same time, the
/// one reported first.
class FailureLog {
 public:
  void Report(const Finding& finding, double time, int step);
  bool empty() const { return first_.step < 0; }
  const ReplayFailure& first() const { return first_; }

 private:
  ReplayFailure first_;
};

/// Writes `failure` into `result`: verdict, failed step, failure time and the
/// detail "step <i> (<primitive>): <detail>" (primitive of trajectory[i]).
void RecordFailure(const ReplayFailure& failure, const std::vector<TrajectoryStep>& trajectory,
                   ReplayResult* result);

/// Before any physics: the first step whose extension exceeds `stroke` (m), or
/// whose root is far outside the region in front of and inside the pod (out of
/// the robot's workspace), is an insufficient reach at time 0.
std::optional<ReplayFailure> CheckWorkspace(const std::vector<TrajectoryStep>& trajectory,
                                            const PodGeometry& pod, double stroke);

/// Item damage: the blade's (20 ms mean) contact force `force` (N) on item
/// `index` of `family` above config.item_damage_force.
std::optional<Finding> JudgeItemForce(int index, const std::string& family, double force,
                                      const ReplayConfig& config);

/// A fabric wall deflected `by_blade` (m, the plate's penetration) or
/// `by_items` (m, the bulge from items the blade pushes) beyond its limit: the
/// back wall's are back_push_through and item_back_push_through (a back-wall
/// push-through), the other walls' lateral_deflection and
/// item_lateral_deflection (a lateral wall collision). The blade's deflection
/// is named when it is over its limit.
std::optional<Finding> JudgeWallDeflection(WallFace face, double by_blade, double by_items,
                                           const ReplayConfig& config);

/// Item `index`'s motion from its settled pose X_BI_start to X_BI_end: fills
/// `item`'s displacement, tilt, toppled (tilt above topple_deg) and ejected
/// (its centre ends more than ejected_margin outside the pod, and did not
/// start that far in front of the opening). An ejection is a finding.
std::optional<Finding> JudgeItemMotion(int index, const std::string& family,
                                       const Eigen::Isometry3d& X_BI_start,
                                       const Eigen::Isometry3d& X_BI_end, const PodGeometry& pod,
                                       const ReplayConfig& config, ItemReplay* item);

/// The extension reached: `achieved` (m) at least `commanded` (m) less the
/// reach tolerance.
bool ReachedExtension(double achieved, double commanded, const ReplayConfig& config);

/// Insufficient reach: the extension not reached, or the tip's depth `tip_x`
/// (m) short of the items' mean depth `mean_item_x` by more than the reach
/// tolerance (when there are items). A force-limited extension (Wall, after
/// the wall was found) goes as deep as the force allows: its depth is
/// reported, not judged, as the static metric omits C_reach for Wall.
std::optional<Finding> JudgeReach(double achieved, double commanded, bool force_limited,
                                  int num_items, double tip_x, double mean_item_x,
                                  const ReplayConfig& config);

/// Blocked: the blade stalled at the force limit with `force` (N) on it,
/// `miss` (m) short of its target.
Finding StalledAtForceLimit(Primitive primitive, double force, double miss);
/// Blocked: the primitive's time ran out `miss` (m) short of its target with
/// `force` (N) on the blade.
Finding StoppedShort(Primitive primitive, double miss, double force);

/// printf of up to three numbers into a string (messages are short).
std::string FormatNumbers(const char* format, double a, double b = 0, double c = 0);

}  // namespace stowsim::validator::internal
