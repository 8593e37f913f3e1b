#pragma once
/// @file The motion profile of a replay (validator/replay.h): the
/// velocity-limited reference the blade controller tracks from one placement
/// to the next. Bin frame B, SI units; frames P and S as in blade_plate.h.

#include <Eigen/Geometry>

#include "core/blade.h"

namespace stowsim::validator::internal {

/// A trapezoidal velocity profile s(t) that rises from 0 to 1: constant
/// acceleration for the first kRamp seconds, constant speed, constant
/// deceleration for the last kRamp seconds. Before 0 it is 0, after
/// duration() it is 1.
class TrapezoidalProfile {
 public:
  static constexpr double kRamp = 0.1;  ///< s: acceleration and deceleration phases

  /// `cruise_time` (s): how long the move takes at full speed, i.e. distance
  /// over speed. The profile lasts max(cruise_time + kRamp, 2 kRamp), so its
  /// top speed is 1 / max(cruise_time, kRamp): a move shorter than a ramp
  /// (a zero-length one too) ramps up and down at once, over 2 kRamp.
  explicit TrapezoidalProfile(double cruise_time);

  double duration() const { return duration_; }
  /// s(t), in [0, 1].
  double Position(double t) const;
  /// ds/dt (1/s): continuous, zero at both ends.
  double Velocity(double t) const;

 private:
  double duration_ = 0;
};

/// A velocity-limited reference from placement `from` to `to`: one
/// TrapezoidalProfile drives root translation (linear), rotation (slerp) and
/// extension (linear) together. Its cruise time is the longer of: the farther
/// of the root and the tip (of a plate `length` long) moved at `speed` (m/s),
/// and the rotation turned at `angular_speed` (rad/s).
class ReferenceMotion {
 public:
  ReferenceMotion(const BladePlacement& from, const BladePlacement& to, double speed,
                  double angular_speed, double length);

  double duration() const { return profile_.duration(); }
  /// The reference placement t seconds in: `from` for t <= 0, `to` from
  /// duration() on.
  BladePlacement At(double t) const;

 private:
  static TrapezoidalProfile ProfileFor(const BladePlacement& from, const BladePlacement& to,
                                       const Eigen::Quaterniond& R_BP_from,
                                       const Eigen::Quaterniond& R_BP_to, double speed,
                                       double angular_speed, double length);

  // Declared in initialisation order: profile_ is made from the rotations.
  BladePlacement from_, to_;
  Eigen::Quaterniond R_BP_from_, R_BP_to_;
  TrapezoidalProfile profile_;
};

}  // namespace stowsim::validator::internal
