#include "sim/pod.h"

#include <cassert>
#include <memory>

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include "core/errors.h"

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

const char* WallFaceName(WallFace face) {
  switch (face) {
    case WallFace::kLeft:
      return "left";
    case WallFace::kRight:
      return "right";
    case WallFace::kTop:
      return "top";
    case WallFace::kBottom:
      return "bottom";
    case WallFace::kBack:
      return "back";
  }
  return "?";
}

PodDescription LoadPodDescription(const std::string& urdf_path) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(urdf_path);
  if (!model) ThrowInputError(urdf_path, "robot", "unparsable", "must be a valid URDF");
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

Eigen::Vector3d PodGeometry::OutwardNormal(WallFace face) {
  switch (face) {
    case WallFace::kLeft:
      return Eigen::Vector3d::UnitY();
    case WallFace::kRight:
      return -Eigen::Vector3d::UnitY();
    case WallFace::kTop:
      return Eigen::Vector3d::UnitZ();
    case WallFace::kBottom:
      return -Eigen::Vector3d::UnitZ();
    case WallFace::kBack:
      return Eigen::Vector3d::UnitX();
  }
  return Eigen::Vector3d::Zero();
}

TriangleMesh PodGeometry::NominalWall(WallFace face, int n) const {
  assert(n >= 2);
  // Corner c00 and the two edge vectors spanning the face.
  const double w2 = width / 2;
  Eigen::Vector3d c00 = Eigen::Vector3d::Zero(), du = c00, dv = c00;
  switch (face) {
    case WallFace::kLeft:
      c00 = {0, w2, 0};
      du = {depth, 0, 0};
      dv = {0, 0, height};
      break;
    case WallFace::kRight:
      c00 = {0, -w2, 0};
      du = {depth, 0, 0};
      dv = {0, 0, height};
      break;
    case WallFace::kTop:
      c00 = {0, -w2, height};
      du = {depth, 0, 0};
      dv = {0, width, 0};
      break;
    case WallFace::kBottom:
      c00 = {0, -w2, 0};
      du = {depth, 0, 0};
      dv = {0, width, 0};
      break;
    case WallFace::kBack:
      c00 = {depth, -w2, 0};
      du = {0, width, 0};
      dv = {0, 0, height};
      break;
  }
  TriangleMesh m;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      m.vertices.push_back(c00 + du * (static_cast<double>(i) / (n - 1)) +
                           dv * (static_cast<double>(j) / (n - 1)));
    }
  }
  // Wind so the triangle normal points into the bin (opposite the outward normal).
  const bool flip = du.cross(dv).dot(OutwardNormal(face)) > 0;
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      if (flip) {
        m.triangles.emplace_back(a, c, b);
        m.triangles.emplace_back(b, c, d);
      } else {
        m.triangles.emplace_back(a, b, c);
        m.triangles.emplace_back(b, d, c);
      }
    }
  }
  return m;
}

TriangleMesh PodGeometry::LipMesh() const {
  return BoxMesh(Eigen::Vector3d(-lip_thickness, -width / 2, 0),
                 Eigen::Vector3d(0, width / 2, lip_height));
}

}  // namespace stowsim::sim
