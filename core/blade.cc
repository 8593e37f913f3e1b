#include "core/blade.h"

#include <cmath>

#include <urdf_model/model.h>

#include "core/errors.h"
#include "core/urdf_file.h"

namespace stowsim {

BladeSpec LoadBladeSpec(const std::string& urdf_path) {
  const urdf::ModelInterfaceSharedPtr model = ReadUrdfFile(urdf_path);
  const urdf::LinkConstSharedPtr link = model->getLink("blade");
  if (!link) ThrowInputError(urdf_path, "link blade", "(missing)", "the blade needs this link");
  if (!link->collision || !link->collision->geometry ||
      link->collision->geometry->type != urdf::Geometry::BOX) {
    ThrowInputError(urdf_path, "link blade.collision", "not a box", "must be a <box> geometry");
  }
  const auto* box = static_cast<const urdf::Box*>(link->collision->geometry.get());
  const urdf::JointConstSharedPtr joint = model->getJoint("extension");
  if (!joint || !joint->limits) {
    ThrowInputError(urdf_path, "joint extension", "(missing)",
                    "needs a prismatic joint with <limit>");
  }
  BladeSpec spec;
  spec.thickness = box->dim.y;
  spec.height = box->dim.z;
  spec.max_extension = joint->limits->upper;
  if (!(spec.thickness > 0 && spec.height > 0)) {
    ThrowInputError(urdf_path, "link blade.collision.box", "non-positive", "sizes must be > 0");
  }
  if (!(spec.max_extension > 0 && spec.max_extension <= 1.0)) {
    ThrowInputError(urdf_path, "joint extension.limit.upper", std::to_string(spec.max_extension),
                    "must be in (0, 1] m");
  }
  return spec;
}

BladePlacement StraightPlacement(double root_x, double y, double z, double roll, double extension) {
  BladePlacement p;
  p.X_BP.linear() = Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()).toRotationMatrix();
  p.X_BP.translation() = Eigen::Vector3d(root_x, y, z);
  p.extension = extension;
  return p;
}

std::vector<Eigen::Vector3d> BladeSamples(const BladeSpec& spec, const BladePlacement& placement,
                                          double spacing) {
  const int intervals =
      std::max(1, static_cast<int>(std::ceil(placement.extension / spacing - 1e-9)));
  const int per_profile = placement.extension > 0 ? intervals + 1 : 1;
  std::vector<Eigen::Vector3d> out;
  out.reserve(3 * per_profile);
  for (const double z : {spec.height / 2, 0.0, -spec.height / 2}) {
    for (int i = 0; i < per_profile; ++i) {
      const double x = per_profile == 1 ? 0.0 : placement.extension * i / intervals;
      out.push_back(placement.X_BP * Eigen::Vector3d(x, 0, z));
    }
  }
  return out;
}

TriangleMesh PlateMesh(const BladeSpec& spec, const BladePlacement& placement) {
  const Eigen::Vector3d lo(0, -spec.thickness / 2, -spec.height / 2);
  const Eigen::Vector3d hi(std::max(placement.extension, 1e-4), spec.thickness / 2,
                           spec.height / 2);
  return BoxMesh(lo, hi).Transformed(placement.X_BP);
}

bool PlateIntersectsBox(const BladeSpec& spec, const BladePlacement& placement,
                        const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  // Oriented box A (plate) against axis-aligned box B: 15 candidate axes.
  const Eigen::Matrix3d R = placement.X_BP.linear();
  const Eigen::Vector3d a_half(placement.extension / 2, spec.thickness / 2, spec.height / 2);
  const Eigen::Vector3d a_center = placement.X_BP * Eigen::Vector3d(placement.extension / 2, 0, 0);
  const Eigen::Vector3d b_half = (hi - lo) / 2;
  const Eigen::Vector3d d = a_center - (hi + lo) / 2;
  const auto separated = [&](const Eigen::Vector3d& axis) {
    const double n = axis.norm();
    if (n < 1e-12) return false;
    const Eigen::Vector3d u = axis / n;
    double ra = 0, rb = 0;
    for (int i = 0; i < 3; ++i) {
      ra += a_half[i] * std::abs(u.dot(R.col(i)));
      rb += b_half[i] * std::abs(u[i]);
    }
    return std::abs(d.dot(u)) > ra + rb;
  };
  for (int i = 0; i < 3; ++i) {
    if (separated(Eigen::Vector3d::Unit(i)) || separated(R.col(i))) return false;
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (separated(R.col(i).cross(Eigen::Vector3d::Unit(j)))) return false;
    }
  }
  return true;
}

}  // namespace stowsim
