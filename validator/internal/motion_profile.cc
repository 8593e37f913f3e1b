#include "validator/internal/motion_profile.h"

#include <algorithm>

#include "validator/internal/blade_plate.h"

namespace stowsim::validator::internal {

TrapezoidalProfile::TrapezoidalProfile(double cruise_time)
    : duration_(std::max(cruise_time + kRamp, 2 * kRamp)) {}

double TrapezoidalProfile::Position(double t) const {
  if (t <= 0) return 0;
  if (t >= duration_) return 1;
  const double T = duration_, r = 1 / (T - kRamp);
  if (t < kRamp) return r * t * t / (2 * kRamp);
  if (t > T - kRamp) return 1 - r * (T - t) * (T - t) / (2 * kRamp);
  return r * (kRamp / 2 + (t - kRamp));
}

double TrapezoidalProfile::Velocity(double t) const {
  if (t <= 0 || t >= duration_) return 0;
  const double T = duration_, r = 1 / (T - kRamp);
  if (t < kRamp) return r * t / kRamp;
  if (t > T - kRamp) return r * (T - t) / kRamp;
  return r;
}

ReferenceMotion::ReferenceMotion(const BladePlacement& from, const BladePlacement& to, double speed,
                                 double angular_speed, double length)
    : from_(from),
      to_(to),
      R_BP_from_(from.X_BP.rotation()),
      R_BP_to_(to.X_BP.rotation()),
      profile_(ProfileFor(from, to, R_BP_from_, R_BP_to_, speed, angular_speed, length)) {}

TrapezoidalProfile ReferenceMotion::ProfileFor(const BladePlacement& from, const BladePlacement& to,
                                               const Eigen::Quaterniond& R_BP_from,
                                               const Eigen::Quaterniond& R_BP_to, double speed,
                                               double angular_speed, double length) {
  const Eigen::Vector3d root_moved = to.X_BP.translation() - from.X_BP.translation();
  const Eigen::Vector3d tip_moved = PlateBodyPose(to, length) * PlateTipInS(length) -
                                    PlateBodyPose(from, length) * PlateTipInS(length);
  const double distance = std::max(root_moved.norm(), tip_moved.norm());
  const double angle = R_BP_from.angularDistance(R_BP_to);
  return TrapezoidalProfile(std::max(distance / speed, angle / angular_speed));
}

BladePlacement ReferenceMotion::At(double t) const {
  const double s = profile_.Position(t);
  BladePlacement placement;
  placement.X_BP = Eigen::Isometry3d::Identity();
  placement.X_BP.linear() = R_BP_from_.slerp(s, R_BP_to_).toRotationMatrix();
  placement.X_BP.translation() = (1 - s) * from_.X_BP.translation() + s * to_.X_BP.translation();
  placement.extension = (1 - s) * from_.extension + s * to_.extension;
  return placement;
}

}  // namespace stowsim::validator::internal
