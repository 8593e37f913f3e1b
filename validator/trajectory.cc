#include "validator/trajectory.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/errors.h"

namespace stowsim::validator {
namespace {

using Eigen::Vector3d;

std::string Fmt(const char* format, double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, value);
  return buf;
}

void CheckFinite(double v, const std::string& context, const std::string& field) {
  if (!std::isfinite(v)) ThrowInputError(context, field, Fmt("%g", v), "must be a finite number");
}

/// `p` moved by `d` (in B) with extension `extension`.
BladePlacement Shifted(BladePlacement p, const Vector3d& d, double extension) {
  p.X_BP.translation() += d;
  p.extension = extension;
  return p;
}

/// `p` with its root's lateral position set to `y` and extension `extension`.
BladePlacement AtLateral(BladePlacement p, double y, double extension) {
  p.X_BP.translation().y() = y;
  p.extension = extension;
  return p;
}

}  // namespace

void CheckPlacement(const BladePlacement& placement, const std::string& context) {
  const Eigen::Matrix4d& M = placement.X_BP.matrix();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) CheckFinite(M(r, c), context, "placement.X_BP");
  }
  CheckFinite(placement.extension, context, "placement.extension");
  // A rotation from a quaternion of norm s is s^2 times orthonormal.
  const Eigen::Matrix3d R = placement.X_BP.linear();
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (err > 2e-3 || R.determinant() < 0) {
    ThrowInputError(context, "placement.X_BP.rotation", Fmt("|R^T R - I| = %.3g", err),
                    "must be a rotation (from a unit quaternion, norm within 1e-3 of 1)");
  }
  if (placement.extension < 0) {
    ThrowInputError(context, "placement.extension", Fmt("%g", placement.extension), "must be >= 0");
  }
}

std::vector<TrajectoryStep> ExpandTrajectory(Strategy strategy, const BladePlacement& critical,
                                             const CostField& field, const PodGeometry& pod,
                                             const BladeSpec& blade, const std::string& context,
                                             const TrajectoryOptions& o, int* critical_step) {
  CheckPlacement(critical, context);
  const double y = critical.X_BP.translation().y();
  const double side = y >= 0 ? 1.0 : -1.0;
  // The blade's face against the nearer side wall's nominal surface.
  const double y_contact = side * (pod.width / 2 - blade.thickness / 2);
  std::vector<TrajectoryStep> t;
  t.push_back({Primitive::kApproach, Shifted(critical, Vector3d(-o.approach_offset, 0, 0), 0.0)});
  int critical_index = 1;
  switch (strategy) {
    case Strategy::kDirect:
      t.push_back({Primitive::kExtendBlade, critical});
      break;
    case Strategy::kCorner: {
      t.push_back({Primitive::kExtendBlade, critical});
      const BladePlacement at_wall = AtLateral(critical, y_contact, critical.extension);
      t.push_back({Primitive::kWallSeek, at_wall});
      const double z_lip = pod.lip_height + blade.height / 2;
      BladePlacement on_lip = at_wall;
      on_lip.X_BP.translation().z() = z_lip;
      t.push_back({Primitive::kLipSeek, on_lip});
      break;
    }
    case Strategy::kWall: {
      // An item in the first centimetres of the Wall band is pushed in first.
      // (Only in front of the critical pose: a critical extension at most as
      // deep needs no push, its line is clear.)
      BladePlacement shallow = critical;
      shallow.extension = std::min(o.item_push_extension, blade.max_extension);
      if (shallow.extension < critical.extension &&
          EvaluateCost(field, blade, shallow, Strategy::kWall).total > 0) {
        t.push_back({Primitive::kItemPush, shallow});
      }
      t.push_back({Primitive::kWallSeek, critical});
      critical_index = static_cast<int>(t.size()) - 1;
      t.push_back({Primitive::kFollowWall, AtLateral(critical, y_contact, critical.extension)});
      // As deep as the items need: the tip past the mean item depth along
      // the blade axis (the replay stops earlier if the force does not allow).
      const Vector3d axis = critical.X_BP.linear().col(0);
      double needed = critical.extension;
      if (field.num_elements() > CostField::kNumWalls && axis.x() > 0.1) {
        needed = (field.mean_item_x() + o.reach_beyond_items - critical.X_BP.translation().x()) /
                 axis.x();
      }
      const double deep = std::clamp(std::max(needed, critical.extension), 0.0,
                                     std::max(blade.max_extension, critical.extension));
      t.push_back({Primitive::kExtendBlade, AtLateral(critical, y_contact, deep)});
      break;
    }
  }
  if (critical_step != nullptr) *critical_step = critical_index;
  return t;
}

}  // namespace stowsim::validator
