#pragma once
/// @file The Bullet world of one replay (validator/replay.h): the pod frame,
/// the settled fabric walls, the items and the blade plate. Bullet's types stop
/// here; replay.cc talks to it in Eigen.

#include <array>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "core/blade.h"
#include "core/pod_geometry.h"
#include "sim/scene.h"

namespace stowsim::validator::internal {

/// Contact forces of one step (N), from the solver's impulses.
struct StepContacts {
  Eigen::Vector3d blade_force = Eigen::Vector3d::Zero();  ///< total on the blade, in B
  std::vector<double> blade_on_item;                      ///< |blade force| on each item
  std::array<double, kNumWallFaces> item_on_wall{};  ///< items' normal load on each fabric wall
};

class ReplayWorld {
 public:
  /// Builds the world; the blade plate (length blade.max_extension) starts at
  /// X_BS, the pose of its body frame S (the centre of the plate box,
  /// internal/blade_plate.h).
  ReplayWorld(const sim::Scene& scene, const BladeSpec& blade, double blade_mass,
              const Eigen::Isometry3d& X_BS);
  ~ReplayWorld();
  ReplayWorld(const ReplayWorld&) = delete;
  ReplayWorld& operator=(const ReplayWorld&) = delete;

  int num_items() const;
  Eigen::Isometry3d ItemPose(int i) const;
  /// Radius of item i's bounding sphere (m).
  double ItemRadius(int i) const;
  /// Holds every item where it is (velocities zero) until the blade, or an
  /// item that is moving again, touches it (a contact point within 0.5 mm):
  /// then it moves freely for the rest of the replay. Unlike Bullet's island
  /// sleeping, which every body whose (fattened) bounding box overlaps the
  /// always-active blade's would leave, only touch wakes an item.
  void FreezeItems();
  bool ItemFrozen(int i) const;
  /// X_BS: the plate body's pose.
  Eigen::Isometry3d BladePose() const;
  /// v_BS: the velocity of S's origin (m/s).
  Eigen::Vector3d BladeVelocity() const;
  /// w_BS (rad/s).
  Eigen::Vector3d BladeAngularVelocity() const;
  /// The blade's inertia tensor about S's origin, in B (kg m^2).
  Eigen::Matrix3d BladeInertia() const;
  double blade_mass() const;

  /// Applies a force at the blade's centre and a torque for the next step.
  void ApplyToBlade(const Eigen::Vector3d& force, const Eigen::Vector3d& torque);
  /// Steps once and returns the contact forces of the step.
  StepContacts Step(double dt);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stowsim::validator::internal
