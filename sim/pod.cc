#include "sim/pod.h"

#include <cassert>
#include <memory>

#include <urdf_model/model.h>

#include "core/errors.h"
#include "core/urdf_file.h"

namespace stowsim::sim {
namespace {

struct LinkBox {
  Eigen::Vector3d center;
  Eigen::Vector3d size;
};

LinkBox RequireBox(const urdf::ModelInterfaceSharedPtr& model, const std::string& file,
                   const std::string& name) {
  const urdf::LinkConstSharedPtr link = model->getLink(name);
  if (!link) ThrowInputError(file, "link " + name, "(missing)", "the pod needs this link");
  if (!link->collision || !link->collision->geometry ||
      link->collision->geometry->type != urdf::Geometry::BOX) {
    ThrowInputError(file, "link " + name + ".collision", "not a box", "must be a <box> geometry");
  }
  const auto* box = static_cast<const urdf::Box*>(link->collision->geometry.get());
  // Link origin from the fixed joint to its parent plus the collision origin.
  Eigen::Vector3d center(link->collision->origin.position.x, link->collision->origin.position.y,
                         link->collision->origin.position.z);
  if (link->parent_joint) {
    const auto& p = link->parent_joint->parent_to_joint_origin_transform.position;
    center += Eigen::Vector3d(p.x, p.y, p.z);
  }
  return {center, Eigen::Vector3d(box->dim.x, box->dim.y, box->dim.z)};
}

}  // namespace

PodDescription LoadPodDescription(const std::string& urdf_path) {
  const urdf::ModelInterfaceSharedPtr model = ReadUrdfFile(urdf_path);
  const LinkBox left = RequireBox(model, urdf_path, "left");
  const LinkBox right = RequireBox(model, urdf_path, "right");
  const LinkBox top = RequireBox(model, urdf_path, "top");
  const LinkBox bottom = RequireBox(model, urdf_path, "bottom");
  const LinkBox back = RequireBox(model, urdf_path, "back");
  const LinkBox lip = RequireBox(model, urdf_path, "lip");
  PodDescription d;
  d.nominal_width = (left.center.y() - left.size.y() / 2) - (right.center.y() + right.size.y() / 2);
  d.nominal_height =
      (top.center.z() - top.size.z() / 2) - (bottom.center.z() + bottom.size.z() / 2);
  d.nominal_depth = back.center.x() - back.size.x() / 2;
  d.wall_thickness = left.size.y();
  d.lip_height = lip.size.z();
  d.lip_thickness = lip.size.x();
  if (!(d.nominal_width > 0 && d.nominal_height > 0 && d.nominal_depth > 0)) {
    ThrowInputError(urdf_path, "interior", "non-positive", "wall links must enclose a box");
  }
  if (!(d.lip_height > 0 && d.lip_height < d.nominal_height)) {
    ThrowInputError(urdf_path, "link lip.size.z", std::to_string(d.lip_height),
                    "must be in (0, interior height)");
  }
  return d;
}

}  // namespace stowsim::sim
