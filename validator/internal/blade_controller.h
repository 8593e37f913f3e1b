#pragma once
/// @file The blade controller of a replay (validator/replay.h, docs/replay.md):
/// a force-limited PD law that makes the plate track its reference, and the
/// admittance law that, once a side wall has been found by force, keeps the
/// blade pressing it with a set force. Bin frame B, SI units; frames P and S
/// as in blade_plate.h.

#include <Eigen/Geometry>

#include "core/blade.h"

namespace stowsim::validator::internal {

/// The plate body's state, as the physics world reports it.
struct PlateState {
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_BS = Eigen::Vector3d::Zero();      ///< m/s, of S's origin
  Eigen::Vector3d w_BS = Eigen::Vector3d::Zero();      ///< rad/s
  Eigen::Matrix3d I_BS = Eigen::Matrix3d::Identity();  ///< kg m^2: inertia about S's origin, in B
  double mass = 1;                                     ///< kg
};

/// The PD law's gains and the robot's limits.
struct TrackingGains {
  double bandwidth = 40;  ///< rad/s: natural frequency, critically damped
  double max_force = 30;  ///< N
  double max_torque = 2;  ///< N m
};

/// What the controller applies to the plate for one step.
struct PlateWrench {
  Eigen::Vector3d force_B = Eigen::Vector3d::Zero();   ///< N, at S's origin
  Eigen::Vector3d torque_B = Eigen::Vector3d::Zero();  ///< N m
  bool saturated = false;  ///< the force demand reached max_force (and was clamped to it)
};

/// The force and torque that drive `plate` toward the reference X_BS_ref that
/// moves to X_BS_next within `dt` (s): force = m (wn^2 e_p + 2 wn (v_ref - v)),
/// torque = I (wn^2 e_r + 2 wn (w_ref - w)) with e_r, w_ref as rotation
/// vectors, each clamped to its limit's norm.
PlateWrench TrackReference(const PlateState& plate, const Eigen::Isometry3d& X_BS_ref,
                           const Eigen::Isometry3d& X_BS_next, double dt,
                           const TrackingGains& gains);

/// The admittance law of force-controlled wall following. Once engaged (a
/// WallSeek or FollowWall has found the side wall), the blade's coordinate
/// along the wall direction is force-controlled for the rest of the
/// trajectory: an offset from the coordinate of the contact moves so that the
/// push-back along the wall direction stays at `follow_force`, whatever
/// lateral position later steps were stored with. So the blade follows the
/// fabric's settled shape instead of being driven into it.
class WallFollower {
 public:
  struct Gains {
    double seek_speed = 0.05;   ///< m/s: the fastest motion toward the wall
    double push_speed = 0.15;   ///< m/s: the fastest motion away from it
    double seek_force = 3.0;    ///< N: admittance = seek_speed / seek_force (m/s per N)
    double follow_force = 3.0;  ///< N: the push-back held
    double max_offset = 0.03;   ///< m: how far the offset may go either way
  };
  explicit WallFollower(const Gains& gains);

  /// Starts following the wall along the unit vector `direction_B` (toward
  /// it), from the coordinate of `contact`'s root along it, offset 0.
  void Engage(const Eigen::Vector3d& direction_B, const BladePlacement& contact);
  bool engaged() const { return engaged_; }
  /// m: the offset from the contact coordinate the law holds now.
  double offset() const { return offset_; }

  /// Moves the offset for one step of `dt` (s) from the blade's (averaged)
  /// external force `f_B`: toward the wall at up to seek_speed while the
  /// push-back -f_B . direction is below follow_force, away at up to
  /// push_speed while above it. Does nothing while not engaged.
  void Regulate(const Eigen::Vector3d& f_B, double dt);
  /// `placement` with its root's coordinate along the wall direction replaced
  /// by the contact coordinate plus the offset; unchanged while not engaged.
  BladePlacement Apply(BladePlacement placement) const;

 private:
  Gains gains_;
  double admittance_;  // m/s per N of force error
  bool engaged_ = false;
  Eigen::Vector3d direction_B_ = Eigen::Vector3d::Zero();
  double contact_ = 0;  // m: the contact's coordinate along direction_B_
  double offset_ = 0;   // m
};

}  // namespace stowsim::validator::internal
