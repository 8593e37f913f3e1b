#include "validator/internal/blade_controller.h"

#include <algorithm>

namespace stowsim::validator::internal {
namespace {

using Eigen::Vector3d;

/// Rotation vector (axis * angle) of R.
Vector3d RotationVector(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

Vector3d Clamp(const Vector3d& v, double max_norm) {
  const double n = v.norm();
  return n > max_norm ? Vector3d(v * (max_norm / n)) : v;
}

}  // namespace

PlateWrench TrackReference(const PlateState& plate, const Eigen::Isometry3d& X_BS_ref,
                           const Eigen::Isometry3d& X_BS_next, double dt,
                           const TrackingGains& gains) {
  const double wn = gains.bandwidth, m = plate.mass;
  const Vector3d v_ref = (X_BS_next.translation() - X_BS_ref.translation()) / dt;
  const Vector3d w_ref =
      RotationVector(X_BS_next.rotation() * X_BS_ref.rotation().transpose()) / dt;
  const Vector3d position_error = X_BS_ref.translation() - plate.X_BS.translation();
  const Vector3d rotation_error =
      RotationVector(X_BS_ref.rotation() * plate.X_BS.rotation().transpose());
  const Vector3d demand = m * (wn * wn * position_error + 2 * wn * (v_ref - plate.v_BS));
  PlateWrench wrench;
  wrench.saturated = demand.norm() >= gains.max_force;
  wrench.force_B = Clamp(demand, gains.max_force);
  wrench.torque_B = Clamp(plate.I_BS * (wn * wn * rotation_error + 2 * wn * (w_ref - plate.w_BS)),
                          gains.max_torque);
  return wrench;
}

WallFollower::WallFollower(const Gains& gains)
    : gains_(gains), admittance_(gains.seek_speed / gains.seek_force) {}

void WallFollower::Engage(const Vector3d& direction_B, const BladePlacement& contact) {
  engaged_ = true;
  direction_B_ = direction_B;
  contact_ = contact.X_BP.translation().dot(direction_B_);
  offset_ = 0;
}

void WallFollower::Regulate(const Vector3d& f_B, double dt) {
  if (!engaged_) return;
  const double push_back = -f_B.dot(direction_B_);
  // Toward the wall at most at seek speed; away from it as fast as pushing.
  const double v = std::clamp(admittance_ * (gains_.follow_force - push_back), -gains_.push_speed,
                              gains_.seek_speed);
  offset_ = std::clamp(offset_ + v * dt, -gains_.max_offset, gains_.max_offset);
}

BladePlacement WallFollower::Apply(BladePlacement placement) const {
  if (!engaged_) return placement;
  const Vector3d p_BP = placement.X_BP.translation();
  placement.X_BP.translation() =
      p_BP + direction_B_ * (contact_ + offset_ - p_BP.dot(direction_B_));
  return placement;
}

}  // namespace stowsim::validator::internal
