#include "validator/internal/element_field.h"

#include <array>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Eigenvalues>

namespace stowsim::validator::internal {
namespace {

/// The region a solid is sampled over and its grid spacing.
double Spacing(const Eigen::AlignedBox3d& region, double base) {
  const double volume = region.sizes().prod();
  return std::max(base, std::cbrt(volume / kMaxNodesPerSolid));
}

Eigen::AlignedBox3d Grown(Eigen::AlignedBox3d box, double by) {
  box.min().array() -= by;
  box.max().array() += by;
  return box;
}

}  // namespace

ExtendedWall ExtendWall(const TriangleMesh& wall, double skirt_width) {
  // Weld exactly coincident vertices so the boundary is found topologically.
  std::map<std::array<double, 3>, int> index_of;
  ExtendedWall out;
  std::vector<int> remap(wall.vertices.size());
  for (size_t i = 0; i < wall.vertices.size(); ++i) {
    const Eigen::Vector3d& v = wall.vertices[i];
    const auto [it, inserted] = index_of.emplace(std::array<double, 3>{v.x(), v.y(), v.z()},
                                                 static_cast<int>(out.mesh.vertices.size()));
    if (inserted) out.mesh.vertices.push_back(v);
    remap[i] = it->second;
  }
  std::set<std::pair<int, int>> directed;
  Eigen::Vector3d area_normal = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3i& t : wall.triangles) {
    const Eigen::Vector3i w(remap[t[0]], remap[t[1]], remap[t[2]]);
    if (w[0] == w[1] || w[1] == w[2] || w[2] == w[0]) continue;
    out.mesh.triangles.push_back(w);
    const auto& v = out.mesh.vertices;
    area_normal += (v[w[1]] - v[w[0]]).cross(v[w[2]] - v[w[0]]);
    for (int e = 0; e < 3; ++e) {
      if (!directed.emplace(w[e], w[(e + 1) % 3]).second) {
        throw std::invalid_argument("wall mesh: edge " + std::to_string(w[e]) + "-" +
                                    std::to_string(w[(e + 1) % 3]) +
                                    " is used twice in one direction, must be an oriented surface");
      }
    }
  }
  if (out.mesh.triangles.empty()) throw std::invalid_argument("wall mesh: no triangles");

  // Boundary: directed edges without their reverse, chained into one loop.
  std::map<int, int> next;
  for (const auto& [i, j] : directed) {
    if (directed.count({j, i})) continue;
    if (!next.emplace(i, j).second) {
      throw std::invalid_argument("wall mesh: boundary vertex " + std::to_string(i) +
                                  " starts two boundary edges, must have one boundary loop");
    }
  }
  if (next.size() < 3)
    throw std::invalid_argument("wall mesh: no boundary, must be an open surface");
  std::vector<int> loop = {next.begin()->first};
  while (true) {
    const auto it = next.find(loop.back());
    if (it == next.end()) throw std::invalid_argument("wall mesh: boundary is not closed");
    if (it->second == loop.front()) break;
    loop.push_back(it->second);
    if (loop.size() > next.size()) throw std::invalid_argument("wall mesh: boundary is not a loop");
  }
  if (loop.size() != next.size()) {
    throw std::invalid_argument(
        "wall mesh: " + std::to_string(next.size() - loop.size()) +
        " boundary edges outside the first loop, must have one boundary loop");
  }

  // Edge plane: least squares through the boundary loop, facing like the triangles.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i : loop) centroid += out.mesh.vertices[i];
  centroid /= static_cast<double>(loop.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (int i : loop) {
    const Eigen::Vector3d d = out.mesh.vertices[i] - centroid;
    covariance += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance);
  if (!(eigen.eigenvalues()[1] > 1e-12 * eigen.eigenvalues()[2])) {
    throw std::invalid_argument("wall mesh: boundary loop is collinear, must span a plane");
  }
  Eigen::Vector3d n = eigen.eigenvectors().col(0).normalized();
  if (n.dot(area_normal) < 0) n = -n;
  out.normal = n;
  out.offset = n.dot(centroid);

  // Skirt: each boundary vertex extruded outward in the plane, mitred at corners.
  const int count = static_cast<int>(loop.size());
  const auto project = [&](const Eigen::Vector3d& p) { return p - n * (n.dot(p) - out.offset); };
  std::vector<Eigen::Vector3d> edge_out(count);
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d e =
        project(out.mesh.vertices[loop[(i + 1) % count]]) - project(out.mesh.vertices[loop[i]]);
    edge_out[i] = e.cross(n).normalized();
  }
  const int first_outer = static_cast<int>(out.mesh.vertices.size());
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d& before = edge_out[(i + count - 1) % count];
    const Eigen::Vector3d dir = (before + edge_out[i]).normalized();
    const double miter = skirt_width / std::max(0.2, dir.dot(edge_out[i]));
    out.mesh.vertices.push_back(project(out.mesh.vertices[loop[i]]) + miter * dir);
  }
  for (int i = 0; i < count; ++i) {
    const int a = loop[i], b = loop[(i + 1) % count];
    const int wa = first_outer + i, wb = first_outer + (i + 1) % count;
    out.mesh.triangles.emplace_back(a, wb, b);
    out.mesh.triangles.emplace_back(a, wa, wb);
  }
  return out;
}

void ElementField::AddClosed(const TriangleMesh& mesh) {
  if (mesh.triangles.empty()) return;
  const double base = closed_spacing_;
  const Eigen::AlignedBox3d region = Grown(mesh.Bounds(), band_ + base);
  Solid solid;
  solid.sdf = SampledSdf(mesh, SignMode::kClosed, region, Spacing(region, base), band_);
  if (solid.sdf.empty()) return;
  solids_.push_back(std::move(solid));
}

void ElementField::AddWall(const TriangleMesh& wall) {
  if (wall.triangles.empty()) return;
  const ExtendedWall extended = ExtendWall(wall, /*skirt_width=*/1.0);
  const double base = wall_spacing_;
  const Eigen::AlignedBox3d region = Grown(wall.Bounds(), band_ + base);
  Solid solid;
  solid.sdf =
      SampledSdf(extended.mesh, SignMode::kOpenSurface, region, Spacing(region, base), band_);
  solid.wall = true;
  solid.normal = extended.normal;
  solid.offset = extended.offset;
  solids_.push_back(std::move(solid));
}

int ElementField::num_nodes() const {
  int total = 0;
  for (const Solid& s : solids_) total += s.sdf.num_nodes();
  return total;
}

int ElementField::num_exact_cells() const {
  int total = 0;
  for (const Solid& s : solids_) total += s.sdf.num_exact_cells();
  return total;
}

int ElementField::num_cells() const {
  int total = 0;
  for (const Solid& s : solids_) total += s.sdf.num_cells();
  return total;
}

}  // namespace stowsim::validator::internal
