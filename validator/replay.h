#pragma once
/// @file Physics replay of a blade insertion: the validator that sees what the
/// static cost cannot (docs/replay.md).
///
/// Each replay builds a fresh Bullet world from a settled sim::Scene (pod frame,
/// settled fabric walls, items at their settled poses with their masses and
/// friction), drives the blade through a trajectory of motion primitives
/// (DESIGN.md §4) with a velocity-limited, force-limited controller, and
/// reports what happened: reach, forces, wall deflection, item motion and a
/// verdict. Bin frame B throughout, SI units. Fixed step (1/240 s by default),
/// no global state: the same inputs give bit-identical results whatever the
/// order of replays or the thread they run on.

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "core/blade.h"
#include "core/enum_names.h"
#include "core/option_checks.h"
#include "core/pod_geometry.h"
#include "sim/scene.h"
#include "validator/static_cost.h"
#include "validator/trajectory.h"

namespace stowsim::validator {

/// Replay parameters and failure thresholds (config/replay.yaml). Defaults
/// equal the shipped file.
struct ReplayConfig {
  double timestep = 1.0 / 240.0;  ///< s, fixed
  // Blade controller: a dynamic plate tracking a velocity-limited reference
  // with a PD law whose force and torque are clamped (docs/replay.md).
  double blade_mass = 0.5;          ///< kg
  double blade_max_force = 30.0;    ///< N: the robot's force limit
  double blade_max_torque = 2.0;    ///< N m
  double blade_bandwidth = 40.0;    ///< rad/s: PD natural frequency (critically damped)
  double approach_speed = 0.3;      ///< m/s
  double extend_speed = 0.3;        ///< m/s
  double seek_speed = 0.05;         ///< m/s: force seeking past the stored pose
  double push_speed = 0.15;         ///< m/s: ItemPush, and seeks up to their stored pose
  double angular_speed = 1.0;       ///< rad/s
  double approach_standoff = 0.03;  ///< m: the blade starts this far in front of the Approach pose
  double position_tolerance = 0.004;  ///< m: a primitive has arrived within this
  double stall_time = 0.3;  ///< s: extra time a primitive gets before it counts as blocked
  // Items relax with the blade outside until at rest; motion is measured from there.
  double presettle_time = 0.2;      ///< s: at least this long
  double presettle_max_time = 1.0;  ///< s: at most this long
  double rest_speed = 0.01;   ///< m/s: an item's fastest point slower than this (mean) is at rest
  double rest_time = 0.2;     ///< s: ... for this long
  double settle_time = 0.25;  ///< s: items settle after the last primitive before measuring
  // Force seeking.
  double wall_seek_force = 3.0;   ///< N: WallSeek / FollowWall stop at this lateral force
  double lip_seek_force = 4.0;    ///< N: LipSeek stops at this downward force
  double seek_overtravel = 0.03;  ///< m: how far past its stored pose a seek may go
  /// N: once found, the side wall is followed pressing it with this force (the
  /// blade slides inside the fabric's give, between the wall and the items)
  double follow_force = 3.0;
  /// N: a force-feedback ExtendBlade (after the wall was found) stops at this
  /// force against its motion (20 ms mean)
  double extend_stop_force = 6.0;
  // Fabric walls as the blade meets them (the items meet the settled shape).
  double wall_stiffness = 1500.0;  ///< N/m: blade-edge load per metre of deflection
  double wall_item_stiffness =
      250.0;  ///< N/m: extra item load per metre (the scene's walls.stiffness)
  // Failure thresholds.
  double reach_tolerance = 0.01;          ///< m: extension short by more is not reached
  double back_push_through = 0.012;       ///< m: back-wall deflection counted as push-through
  double lateral_deflection = 0.01;       ///< m: side/top wall deflection counted as a collision
  double item_back_push_through = 0.03;   ///< m: back-wall bulge from items the blade pushes
  double item_lateral_deflection = 0.02;  ///< m: side/top-wall bulge from items the blade pushes
  double item_damage_force = 50.0;        ///< N: blade-on-item force (20 ms mean) that damages
  double ejected_margin = 0.01;           ///< m: an item centre this far outside the pod is ejected
  double topple_deg = 45.0;               ///< deg: item tilt counted as toppled
};

/// The rules the fields of `config` break (NaN fails every rule), named as
/// in the YAML file ("<section>.<field> = <value>, <rule>", e.g. "blade.mass
/// = -1, must be > 0"); none for a valid config. The YAML reader applies the
/// same check to what it read, so a config built in code is held to it too.
OptionChecks CheckReplayConfig(const ReplayConfig& config);

/// Loads and validates config/replay.yaml (every field optional; unknown keys
/// refused): parses it, then CheckReplayConfig. Throws InputError "file:
/// field = value, rule" for the first bad field.
ReplayConfig LoadReplayConfig(const std::string& path);
ReplayConfig ParseReplayConfig(const std::string& text, const std::string& file);

enum class ReplayVerdict {
  kSuccess = 0,
  kBlocked = 1,
  kBackWallPushThrough = 2,
  kLateralWallCollision = 3,
  kItemDamageForce = 4,
  kItemEjected = 5,
  kInsufficientReach = 6,
};
constexpr int kNumReplayVerdicts = 7;
/// Their names (the shards' replay/verdict `name`, reports, replay CSVs): Name(v)
/// (core/enum_names.h).
inline constexpr EnumName<ReplayVerdict> kReplayVerdictNames[] = {
    {ReplayVerdict::kSuccess, "success"},
    {ReplayVerdict::kBlocked, "blocked"},
    {ReplayVerdict::kBackWallPushThrough, "back-wall push-through"},
    {ReplayVerdict::kLateralWallCollision, "lateral wall collision"},
    {ReplayVerdict::kItemDamageForce, "item damage force"},
    {ReplayVerdict::kItemEjected, "item ejected"},
    {ReplayVerdict::kInsufficientReach, "insufficient reach"}};
constexpr const auto& EnumNames(ReplayVerdict) { return kReplayVerdictNames; }

struct ItemReplay {
  double max_blade_force = 0;  ///< N: largest blade-on-item contact force (damage proxy)
  double displacement = 0;     ///< m: centre moved, settled start to end
  double tilt = 0;             ///< rad: rotation of the item's z axis, start to end
  bool ejected = false;
  bool toppled = false;
};

struct ReplayResult {
  ReplayVerdict verdict = ReplayVerdict::kSuccess;
  std::string detail;              ///< what failed, in words (empty on success)
  int failed_step = -1;            ///< trajectory index where the first failure happened; -1 none
  double failure_time = 0;         ///< s into the replay
  double commanded_extension = 0;  ///< m, of the last step
  double achieved_extension = 0;   ///< m, along the commanded blade axis from the commanded root
  bool reached_extension = false;  ///< achieved >= commanded - reach_tolerance
  double max_blade_force = 0;      ///< N: largest total external force on the blade (20 ms mean)
  std::array<double, kNumWallFaces> max_wall_deflection{};  ///< m per face (WallFace order)
  bool back_push_through = false;
  bool lateral_push_through = false;
  std::vector<ItemReplay> items;  ///< scene item order
  int items_ejected = 0, items_toppled = 0;
  double max_item_displacement = 0;  ///< m
  double max_item_tilt = 0;          ///< rad
  int steps = 0;                     ///< physics steps taken
  double presettle_time = 0;         ///< s the items took to come to rest (bounded)

  bool success() const { return verdict == ReplayVerdict::kSuccess; }
};

/// A snapshot for rendering: the blade placement reached and every item pose.
struct ReplayFrame {
  double time = 0;
  int step = 0;  ///< trajectory step being executed
  BladePlacement blade;
  std::vector<Eigen::Isometry3d> X_BI;
};

struct ReplayOptions {
  /// Called every `frame_every` physics steps (and once at the end) when set.
  std::function<void(const ReplayFrame&)> on_frame;
  int frame_every = 8;
};

/// Replays `trajectory` in `scene`. Throws std::invalid_argument when
/// CheckReplayConfig(config) finds a violation. Every placement is checked first
/// (CheckPlacement, naming `context`); an empty trajectory is an InputError.
/// A placement outside the pod is not an error: it is replayed (or refused
/// as out of the workspace) and reported as a failure.
ReplayResult Replay(const sim::Scene& scene, const BladeSpec& blade,
                    const std::vector<TrajectoryStep>& trajectory, const ReplayConfig& config,
                    const std::string& context, const ReplayOptions& options = {});

/// One line: "success" or "blocked at step 1 (ExtendBlade): ...".
std::string FormatReplayResult(const ReplayResult& result);

}  // namespace stowsim::validator
