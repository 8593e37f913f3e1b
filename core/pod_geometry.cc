#include "core/pod_geometry.h"

#include <cassert>

namespace stowsim {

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

}  // namespace stowsim
