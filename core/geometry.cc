#include "core/geometry.h"

#include <cassert>

namespace stowsim {

Eigen::AlignedBox3d TriangleMesh::Bounds() const {
  Eigen::AlignedBox3d box;
  for (const auto& v : vertices) box.extend(v);
  return box;
}

double TriangleMesh::Volume() const {
  double six_v = 0.0;
  for (const auto& t : triangles) {
    six_v += vertices[t[0]].dot(vertices[t[1]].cross(vertices[t[2]]));
  }
  return six_v / 6.0;
}

TriangleMesh TriangleMesh::Transformed(const Eigen::Isometry3d& X) const {
  TriangleMesh out = *this;
  for (auto& v : out.vertices) v = X * v;
  return out;
}

TriangleMesh TriangleMesh::Scaled(const Eigen::Vector3d& scale) const {
  TriangleMesh out = *this;
  for (auto& v : out.vertices) v = v.cwiseProduct(scale);
  return out;
}

void TriangleMesh::Append(const TriangleMesh& other) {
  const int offset = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const auto& t : other.triangles) triangles.push_back(t + Eigen::Vector3i::Constant(offset));
}

TriangleMesh BoxMesh(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(),
                            (i & 4) ? hi.z() : lo.z());
  }
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.emplace_back(q[0], q[1], q[2]);
    m.triangles.emplace_back(q[0], q[2], q[3]);
  }
  return m;
}

std::array<double, 7> PoseToArray(const Eigen::Isometry3d& X) {
  Eigen::Quaterniond q(X.rotation());
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  const Eigen::Vector3d p = X.translation();
  return {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()};
}

Eigen::Isometry3d PoseFromArray(const std::array<double, 7>& a) {
  Eigen::Quaterniond q(a[3], a[4], a[5], a[6]);
  q.normalize();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = Eigen::Vector3d(a[0], a[1], a[2]);
  return X;
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                         const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(up);
  assert(x.norm() > 1e-9 && "LookAt: view direction parallel to up");
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  X_BC.linear().col(0) = x;
  X_BC.linear().col(1) = y;
  X_BC.linear().col(2) = z;
  X_BC.translation() = eye;
  return X_BC;
}

}  // namespace stowsim
