// Physics replay (validator/replay.h). Replay() checks its inputs and runs a
// Replayer: the loop that steps the physics world, asks the controller
// (internal/blade_controller.h) for the blade's wrench along the motion
// profile (internal/motion_profile.h), adds the fabric walls' push
// (internal/fabric_wall.h), records what it measures and hands it to the
// verdict logic (internal/replay_verdict.h). Frames as in
// internal/blade_plate.h: B bin, P blade root, S plate body, I item, T tip.
#include "validator/replay.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/errors.h"
#include "validator/internal/blade_controller.h"
#include "validator/internal/blade_plate.h"
#include "validator/internal/fabric_wall.h"
#include "validator/internal/motion_profile.h"
#include "validator/internal/replay_verdict.h"
#include "validator/internal/replay_world.h"

namespace stowsim::validator {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using internal::PlacementFromPlateBody;
using internal::PlateBodyPose;

bool IsSeek(Primitive p) {
  return p == Primitive::kWallSeek || p == Primitive::kLipSeek || p == Primitive::kFollowWall;
}

/// How one trajectory step runs. A seek moves to its stored placement
/// (stopping early on contact), then creeps on at seek speed for up to the
/// overtravel until it feels the force.
struct StepPlan {
  struct Phase {
    BladePlacement goal;
    double speed;
  };
  bool seek = false;
  bool lateral_seek = false;    ///< WallSeek or FollowWall
  bool force_feedback = false;  ///< an ExtendBlade after the wall was found
  Vector3d seek_direction_B = Vector3d::Zero();
  double seek_force = 0;  ///< N: a seek stops at this push-back along its direction
  std::vector<Phase> phases;
};

StepPlan PlanStep(const TrajectoryStep& step, bool wall_engaged, const ReplayConfig& config) {
  StepPlan plan;
  plan.seek = IsSeek(step.primitive);
  // An ExtendBlade after the wall was found goes as deep as the force allows.
  plan.force_feedback = wall_engaged && step.primitive == Primitive::kExtendBlade;
  if (step.primitive == Primitive::kLipSeek) {
    plan.seek_direction_B = -Vector3d::UnitZ();
  } else if (plan.seek) {
    plan.seek_direction_B = Vector3d(0, step.placement.X_BP.translation().y() >= 0 ? 1.0 : -1.0, 0);
  }
  plan.lateral_seek = plan.seek && step.primitive != Primitive::kLipSeek;
  double speed = config.extend_speed;
  switch (step.primitive) {
    case Primitive::kApproach:
      speed = config.approach_speed;
      break;
    case Primitive::kExtendBlade:
      speed = config.extend_speed;
      break;
    case Primitive::kWallSeek:
    case Primitive::kLipSeek:
    case Primitive::kFollowWall:
    case Primitive::kItemPush:
      speed = config.push_speed;
      break;
  }
  plan.seek_force =
      step.primitive == Primitive::kLipSeek ? config.lip_seek_force : config.wall_seek_force;
  plan.phases = {{step.placement, speed}};
  if (plan.seek && config.seek_overtravel > 0) {
    BladePlacement further = step.placement;
    further.X_BP.translation() += plan.seek_direction_B * config.seek_overtravel;
    plan.phases.push_back({further, config.seek_speed});
  }
  return plan;
}

internal::WallFollower::Gains FollowerGainsOf(const ReplayConfig& config) {
  internal::WallFollower::Gains gains;
  gains.seek_speed = config.seek_speed;
  gains.push_speed = config.push_speed;
  gains.seek_force = config.wall_seek_force;
  gains.follow_force = config.follow_force;
  gains.max_offset = config.seek_overtravel;
  return gains;
}

/// One replay's physics loop and what it measures. Run() once.
class Replayer {
 public:
  Replayer(const sim::Scene& scene, const BladeSpec& blade,
           const std::vector<TrajectoryStep>& trajectory, const ReplayConfig& config,
           const ReplayOptions& options, ReplayResult* result);
  void Run();

 private:
  enum class PhaseEnd { kDone, kContact, kBlocked };

  Vector3d StepOnce(const BladePlacement& now, const BladePlacement& next);
  double WatchItems(const internal::StepContacts& contacts);
  void WatchWalls(const internal::StepContacts& contacts, const internal::WallPress& press,
                  double pushing);
  void EmitFrame();
  void Presettle();
  bool ExecuteStep(int index);
  PhaseEnd RunPhase(const TrajectoryStep& step, const StepPlan& plan, const StepPlan::Phase& phase);
  void SettleAndJudge();
  BladePlacement HeldHere() const;

  const sim::Scene& scene_;
  const std::vector<TrajectoryStep>& trajectory_;
  const ReplayConfig& config_;
  const ReplayOptions& options_;
  ReplayResult& result_;
  const double length_, dt_;
  const int num_items_;
  // Blade-on-item forces are averaged over ~20 ms: single-step impulse spikes
  // of rigid contact are not forces an item feels.
  const double force_rate_;

  BladePlacement held_;       // where the blade holds between primitives
  BladePlacement frame_ref_;  // the reference being tracked (frames show its extension)
  internal::ReplayWorld world_;
  const std::vector<internal::FabricWall> walls_;
  const std::vector<Vector3d> samples_S_;
  const internal::TrackingGains tracking_;
  internal::WallFollower follower_;
  internal::ItemWallLoad wall_loads_;
  internal::FailureLog failures_;

  std::vector<Isometry3d> X_BI_start_;
  double mean_item_x_ = 0;
  std::vector<double> item_force_;            // N, 20 ms mean, per item
  Vector3d f_B_external_ = Vector3d::Zero();  // N, 20 ms mean, on the blade
  bool saturated_ = false;                    // the PD force hit the robot's limit in the last step
  double time_ = 0;
  int current_step_ = 0;
  double achieved_ = 0;
  bool have_extension_step_ = false;
  bool force_limited_extension_ = false;  // the last ExtendBlade ran under force feedback
};

internal::TrackingGains TrackingGainsOf(const ReplayConfig& config) {
  internal::TrackingGains gains;
  gains.bandwidth = config.blade_bandwidth;
  gains.max_force = config.blade_max_force;
  gains.max_torque = config.blade_max_torque;
  return gains;
}

/// The blade starts `approach_standoff` in front of the first placement.
BladePlacement Standoff(const BladePlacement& first, const ReplayConfig& config) {
  BladePlacement held = first;
  held.X_BP.translation().x() -= config.approach_standoff;
  return held;
}

Replayer::Replayer(const sim::Scene& scene, const BladeSpec& blade,
                   const std::vector<TrajectoryStep>& trajectory, const ReplayConfig& config,
                   const ReplayOptions& options, ReplayResult* result)
    : scene_(scene),
      trajectory_(trajectory),
      config_(config),
      options_(options),
      result_(*result),
      length_(blade.max_extension),
      dt_(config.timestep),
      num_items_(static_cast<int>(scene.items.size())),
      force_rate_(std::min(1.0, config.timestep / 0.02)),
      held_(Standoff(trajectory.front().placement, config)),
      frame_ref_(held_),
      world_(scene, blade, config.blade_mass, PlateBodyPose(held_, blade.max_extension)),
      walls_(internal::FabricWallsFromScene(scene)),
      samples_S_(internal::PlateSamplesInS(blade)),
      tracking_(TrackingGainsOf(config)),
      follower_(FollowerGainsOf(config)),
      wall_loads_(config.timestep),
      X_BI_start_(num_items_),
      item_force_(num_items_, 0.0) {
  for (int i = 0; i < num_items_; ++i) {
    X_BI_start_[i] = scene.items[i].X_BI;
    mean_item_x_ += X_BI_start_[i].translation().x() / num_items_;
  }
}

void Replayer::Run() {
  Presettle();
  for (int i = 0; i < static_cast<int>(trajectory_.size()); ++i) {
    if (ExecuteStep(i)) break;  // blocked
  }
  SettleAndJudge();
}

/// The placement the blade is at now, with the extension being tracked.
BladePlacement Replayer::HeldHere() const {
  return PlacementFromPlateBody(world_.BladePose(), frame_ref_.extension, length_);
}

// One physics step tracking reference `now` (moving toward `next`); returns
// the external force on the blade (contacts plus fabric walls).
Vector3d Replayer::StepOnce(const BladePlacement& now, const BladePlacement& next) {
  internal::PlateState plate;
  plate.X_BS = world_.BladePose();
  plate.v_BS = world_.BladeVelocity();
  plate.w_BS = world_.BladeAngularVelocity();
  plate.I_BS = world_.BladeInertia();
  plate.mass = world_.blade_mass();
  const internal::PlateWrench control = internal::TrackReference(
      plate, PlateBodyPose(now, length_), PlateBodyPose(next, length_), dt_, tracking_);
  saturated_ = control.saturated;
  const internal::WallPress press =
      internal::PressPlateIntoWalls(walls_, samples_S_, plate.X_BS, config_.wall_stiffness);
  world_.ApplyToBlade(control.force_B + press.force_B, control.torque_B + press.torque_B);
  const internal::StepContacts contacts = world_.Step(dt_);
  time_ += dt_;
  ++result_.steps;

  const Vector3d f_B_step = contacts.blade_force + press.force_B;
  f_B_external_ += force_rate_ * (f_B_step - f_B_external_);
  result_.max_blade_force = std::max(result_.max_blade_force, f_B_external_.norm());
  const double pushing = WatchItems(contacts);
  WatchWalls(contacts, press, pushing);
  if (options_.on_frame && result_.steps % std::max(1, options_.frame_every) == 0) EmitFrame();
  return f_B_step;
}

// Averages the blade's force on each item and judges it; returns the sum
// (N): how hard the blade pushes the items.
double Replayer::WatchItems(const internal::StepContacts& contacts) {
  double pushing = 0;
  for (int i = 0; i < num_items_; ++i) {
    ItemReplay& item = result_.items[i];
    item_force_[i] += force_rate_ * (contacts.blade_on_item[i] - item_force_[i]);
    item.max_blade_force = std::max(item.max_blade_force, item_force_[i]);
    pushing += item_force_[i];
    if (const auto finding =
            internal::JudgeItemForce(i, scene_.items[i].family, item_force_[i], config_)) {
      failures_.Report(*finding, time_, current_step_);
    }
  }
  return pushing;
}

// Each fabric wall's deflection, by the blade and by the items it pushes.
void Replayer::WatchWalls(const internal::StepContacts& contacts, const internal::WallPress& press,
                          double pushing) {
  for (const internal::FabricWall& wall : walls_) {
    const int f = static_cast<int>(wall.face);
    wall_loads_.Update(f, contacts.item_on_wall[f], result_.steps == 1);
    const double by_blade = press.penetration[f];
    const double by_items = wall_loads_.Bulge(f, pushing, config_.wall_item_stiffness);
    result_.max_wall_deflection[f] =
        std::max(result_.max_wall_deflection[f], std::max(by_blade, by_items));
    const auto finding = internal::JudgeWallDeflection(wall.face, by_blade, by_items, config_);
    if (!finding) continue;
    const bool back = finding->verdict == ReplayVerdict::kBackWallPushThrough;
    (back ? result_.back_push_through : result_.lateral_push_through) = true;
    failures_.Report(*finding, time_, current_step_);
  }
}

void Replayer::EmitFrame() {
  if (!options_.on_frame) return;
  ReplayFrame frame;
  frame.time = time_;
  frame.step = current_step_;
  frame.blade = HeldHere();
  for (int i = 0; i < num_items_; ++i) frame.X_BI.push_back(world_.ItemPose(i));
  options_.on_frame(frame);
}

// The items relax in this world with the blade still outside until they are
// at rest, at least presettle_time and at most presettle_max_time; item
// motion is measured from here, the wall-load baseline is taken here.
void Replayer::Presettle() {
  const int min_steps = std::max(12, static_cast<int>(std::lround(config_.presettle_time / dt_)));
  const int max_steps =
      std::max(min_steps, static_cast<int>(std::lround(config_.presettle_max_time / dt_)));
  const int rest_steps = std::max(1, static_cast<int>(std::lround(config_.rest_time / dt_)));
  // Speeds are means over windows of half the rest time (instantaneous
  // contact jitter averages out): an item whose fastest point moved less
  // than rest_speed * window in two windows running is at rest.
  const int window = std::max(1, rest_steps / 2);
  std::vector<int> still_windows(num_items_, 0);
  std::vector<Isometry3d> X_BI_window(num_items_);
  for (int i = 0; i < num_items_; ++i) X_BI_window[i] = world_.ItemPose(i);
  for (int k = 0; k < max_steps; ++k) {
    StepOnce(held_, held_);
    if ((k + 1) % window != 0) continue;
    bool all = true;
    for (int i = 0; i < num_items_; ++i) {
      const Isometry3d X_BI = world_.ItemPose(i);
      const double moved =
          (X_BI.translation() - X_BI_window[i].translation()).norm() +
          Eigen::AngleAxisd(X_BI.rotation() * X_BI_window[i].rotation().transpose()).angle() *
              world_.ItemRadius(i);
      X_BI_window[i] = X_BI;
      still_windows[i] = moved < config_.rest_speed * window * dt_ ? still_windows[i] + 1 : 0;
      all = all && still_windows[i] >= 2;
    }
    if (k + 1 >= min_steps && all) break;
  }
  result_.presettle_time = time_;
  // The settled scene is at rest (the generator's criterion): motion left
  // now, in a fresh world without warm-started contacts, is numerical
  // creep. Every item is held until the blade, or an item it moves,
  // touches it.
  world_.FreezeItems();
  for (int i = 0; i < num_items_; ++i) X_BI_start_[i] = world_.ItemPose(i);
  wall_loads_.SetBaseline();
}

// Runs trajectory step `index`; returns whether it was blocked (the replay
// then stops executing steps).
bool Replayer::ExecuteStep(int index) {
  current_step_ = index;
  const TrajectoryStep& step = trajectory_[index];
  const StepPlan plan = PlanStep(step, follower_.engaged(), config_);
  // A lateral seek while the wall is held already ends at once: the wall is found.
  if (plan.lateral_seek && follower_.engaged()) return false;
  PhaseEnd end = PhaseEnd::kDone;
  for (size_t ph = 0; ph < plan.phases.size() && end == PhaseEnd::kDone; ++ph) {
    end = RunPhase(step, plan, plan.phases[ph]);
  }
  // After a lateral seek the wall coordinate is force-controlled, also when
  // the seek ran out of overtravel (the regulation keeps seeking then).
  if (plan.lateral_seek && !follower_.engaged()) follower_.Engage(plan.seek_direction_B, held_);
  if (step.primitive == Primitive::kExtendBlade || !have_extension_step_) {
    // Extension reached: the actual tip along the commanded blade axis, from
    // the commanded root (for a seek or under wall contact, the root where
    // it stopped).
    const Vector3d p_BT = world_.BladePose() * internal::PlateTipInS(length_);
    const BladePlacement& commanded = plan.seek || follower_.engaged() ? held_ : step.placement;
    achieved_ = (p_BT - commanded.X_BP.translation()).dot(commanded.X_BP.linear().col(0));
    result_.commanded_extension = step.placement.extension;
    have_extension_step_ = step.primitive == Primitive::kExtendBlade;
    force_limited_extension_ = plan.force_feedback;
  }
  return end == PhaseEnd::kBlocked;
}

// Tracks one phase's reference motion from the held placement to its goal
// until the blade arrives, feels its seek force (kContact), is stopped by the
// items under force feedback, or stalls or runs out of time (kBlocked).
Replayer::PhaseEnd Replayer::RunPhase(const TrajectoryStep& step, const StepPlan& plan,
                                      const StepPlan::Phase& phase) {
  // Under wall contact the goal keeps the wall coordinate (Apply adds the
  // regulated offset at every step).
  const BladePlacement goal = follower_.Apply(phase.goal);
  const internal::ReferenceMotion reference(held_, goal, phase.speed, config_.angular_speed,
                                            length_);
  double stalled_for = 0;  // s at the force limit without moving
  for (double t = 0;; t += dt_) {
    follower_.Regulate(f_B_external_, dt_);
    frame_ref_ = follower_.Apply(reference.At(t));
    const Vector3d f_B_step = StepOnce(frame_ref_, follower_.Apply(reference.At(t + dt_)));
    const bool stalled = saturated_ && world_.BladeVelocity().norm() < 0.01;
    stalled_for = stalled ? stalled_for + dt_ : 0;
    if (plan.seek && t > 2 * dt_ && -f_B_step.dot(plan.seek_direction_B) >= plan.seek_force) {
      held_ = HeldHere();
      return PhaseEnd::kContact;  // found the wall or lip by force
    }
    if (plan.force_feedback && t > 2 * dt_ &&
        -f_B_external_.dot(frame_ref_.X_BP.linear().col(0)) >= config_.extend_stop_force) {
      held_ = HeldHere();
      return PhaseEnd::kDone;  // the items resist: as deep as the force allows
    }
    const Isometry3d X_BS_goal = PlateBodyPose(follower_.Apply(goal), length_);
    const double miss = (world_.BladePose().translation() - X_BS_goal.translation()).norm();
    if (stalled_for >= config_.stall_time) {
      held_ = HeldHere();
      if (plan.force_feedback)
        return PhaseEnd::kDone;  // as deep as the force allows: reach decides
      failures_.Report(internal::StalledAtForceLimit(step.primitive, f_B_step.norm(), miss), time_,
                       current_step_);
      return PhaseEnd::kBlocked;
    }
    if (t + dt_ < reference.duration()) continue;
    const Isometry3d X_BS = world_.BladePose();
    const double turn =
        Eigen::AngleAxisd(X_BS.rotation() * X_BS_goal.rotation().transpose()).angle();
    if (miss <= config_.position_tolerance && turn <= 0.03) {
      held_ = goal;
      return PhaseEnd::kDone;
    }
    if (t + dt_ >= reference.duration() + config_.stall_time) {
      // Soft resistance (fabric, light items) leaves a small residual: done.
      held_ = HeldHere();
      if (miss <= config_.reach_tolerance || plan.force_feedback) return PhaseEnd::kDone;
      failures_.Report(internal::StoppedShort(step.primitive, miss, f_B_step.norm()), time_,
                       current_step_);
      return PhaseEnd::kBlocked;
    }
  }
}

// Holds the last pose (still pressing the wall when in contact) while the
// items settle, then measures and judges the end state.
void Replayer::SettleAndJudge() {
  const int settle_steps = static_cast<int>(std::lround(config_.settle_time / dt_));
  for (int k = 0; k < settle_steps; ++k) {
    follower_.Regulate(f_B_external_, dt_);
    frame_ref_ = follower_.Apply(held_);
    StepOnce(frame_ref_, frame_ref_);
  }
  EmitFrame();

  const double tip_x = (world_.BladePose() * internal::PlateTipInS(length_)).x();
  result_.achieved_extension = achieved_;
  for (int i = 0; i < num_items_; ++i) {
    ItemReplay& item = result_.items[i];
    const auto finding = internal::JudgeItemMotion(i, scene_.items[i].family, X_BI_start_[i],
                                                   world_.ItemPose(i), scene_.pod, config_, &item);
    result_.items_ejected += item.ejected ? 1 : 0;
    result_.items_toppled += item.toppled ? 1 : 0;
    result_.max_item_displacement = std::max(result_.max_item_displacement, item.displacement);
    result_.max_item_tilt = std::max(result_.max_item_tilt, item.tilt);
    if (finding) failures_.Report(*finding, time_, current_step_);
  }
  result_.reached_extension =
      internal::ReachedExtension(achieved_, result_.commanded_extension, config_);
  if (const auto finding =
          internal::JudgeReach(achieved_, result_.commanded_extension, force_limited_extension_,
                               num_items_, tip_x, mean_item_x_, config_)) {
    failures_.Report(*finding, time_, current_step_);
  }
  if (!failures_.empty()) internal::RecordFailure(failures_.first(), trajectory_, &result_);
}

}  // namespace

ReplayResult Replay(const sim::Scene& scene, const BladeSpec& blade,
                    const std::vector<TrajectoryStep>& trajectory, const ReplayConfig& config,
                    const std::string& context, const ReplayOptions& options) {
  CheckReplayConfig(config).ThrowInvalidArgumentIfAny("ReplayConfig");
  if (trajectory.empty()) {
    ThrowInputError(context, "trajectory", "(empty)", "must hold at least one step");
  }
  for (size_t i = 0; i < trajectory.size(); ++i) {
    CheckPlacement(trajectory[i].placement, context + " trajectory[" + std::to_string(i) + "]");
  }
  ReplayResult result;
  result.items.resize(scene.items.size());
  result.commanded_extension = trajectory.back().placement.extension;
  // A root far outside the region in front of and inside the pod is out of
  // the robot's workspace: a failure, not something to simulate for minutes.
  if (const auto failure = internal::CheckWorkspace(trajectory, scene.pod, blade.max_extension)) {
    internal::RecordFailure(*failure, trajectory, &result);
    return result;
  }
  Replayer(scene, blade, trajectory, config, options, &result).Run();
  return result;
}

std::string FormatReplayResult(const ReplayResult& r) {
  if (r.success()) {
    return internal::FormatNumbers("success: extension %.1f/%.1f cm, blade force %.1f N",
                                   100 * r.achieved_extension, 100 * r.commanded_extension,
                                   r.max_blade_force);
  }
  return std::string(Name(r.verdict)) + " at " + r.detail;
}

}  // namespace stowsim::validator
