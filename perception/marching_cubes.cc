#include "perception/marching_cubes.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "perception/internal/p2_mc_tables.h"

namespace stowsim::perception {

void ScalarGrid::Reset(const Eigen::Vector3d& grid_origin, double grid_spacing,
                       const Eigen::Vector3i& grid_size, float fill) {
  origin = grid_origin;
  spacing = grid_spacing;
  size = grid_size.cwiseMax(0);
  values.assign(static_cast<size_t>(size.x()) * size.y() * size.z(), fill);
}

TriangleMesh MarchingCubes(const ScalarGrid& grid, float iso) {
  TriangleMesh mesh;
  const Eigen::Vector3i n = grid.size;
  if (n.minCoeff() <= 0) return mesh;
  assert(grid.values.size() == static_cast<size_t>(n.prod()));

  // Copy into a grid padded by one outside layer on every side.
  float deviation = 1.0f;
  for (const float v : grid.values) deviation = std::max(deviation, std::abs(v - iso));
  const float outside = iso + deviation;
  const int px = n.x() + 2, py = n.y() + 2, pz = n.z() + 2;
  const auto pidx = [py, pz](int i, int j, int k) { return (i * py + j) * pz + k; };
  std::vector<float> f(static_cast<size_t>(px) * py * pz, outside);
  std::vector<uint8_t> in(f.size(), 0);
  bool any_inside = false;
  for (int i = 0; i < n.x(); ++i) {
    for (int j = 0; j < n.y(); ++j) {
      const float* src = &grid.values[grid.Index(i, j, 0)];
      const int dst = pidx(i + 1, j + 1, 1);
      for (int k = 0; k < n.z(); ++k) {
        f[dst + k] = src[k];
        const bool inside = src[k] < iso;
        in[dst + k] = inside;
        any_inside |= inside;
      }
    }
  }
  if (!any_inside) return mesh;

  const auto& table = internal::MarchingCubesTable();
  // Corner c of the cube at (i, j, k) is sample (i, j, k) + offset(c).
  std::array<int, 8> corner_offset;
  for (int c = 0; c < 8; ++c) corner_offset[c] = pidx(c & 1, (c >> 1) & 1, (c >> 2) & 1);
  std::array<std::array<int, 2>, 12> edge_corners;
  for (int e = 0; e < 12; ++e) edge_corners[e] = internal::CubeEdgeCorners(e);

  // One vertex per crossed grid edge, found by the edge's lower sample and axis.
  // The cubes of x-slab i only reach edges whose lower sample lies in slab i or
  // i + 1, so the slots of two slabs are kept, slab s in half s % 2, and a half
  // is cleared before the slab two further on takes it over.
  const size_t slab = static_cast<size_t>(py) * pz;
  std::vector<int> vertex_of_edge(3 * 2 * slab, -1);
  const auto edge_vertex = [&](int base, int e) {
    const int a = base + corner_offset[edge_corners[e][0]];
    const int b = base + corner_offset[edge_corners[e][1]];
    int& slot = vertex_of_edge[3 * (static_cast<size_t>(a) % (2 * slab)) + e / 4];
    if (slot < 0) {
      slot = static_cast<int>(mesh.vertices.size());
      const float fa = f[a], fb = f[b];
      double t = (iso - fa) / static_cast<double>(fb - fa);
      t = std::clamp(t, 1e-3, 1.0 - 1e-3);
      const int ak = a % pz, aj = (a / pz) % py, ai = a / (py * pz);
      Eigen::Vector3d p(ai - 1, aj - 1, ak - 1);
      p[e / 4] += t;
      mesh.vertices.push_back(grid.origin + grid.spacing * p);
    }
    return slot;
  };

  for (int i = 0; i + 1 < px; ++i) {
    if (i > 0) {
      // Slab i - 1 is done with; its half now holds slab i + 1, whose edges are new.
      const auto half = vertex_of_edge.begin() + 3 * ((i + 1) % 2) * slab;
      std::fill(half, half + 3 * slab, -1);
    }
    for (int j = 0; j + 1 < py; ++j) {
      const int row = pidx(i, j, 0);
      for (int k = 0; k + 1 < pz; ++k) {
        const int base = row + k;
        int cube = 0;
        for (int c = 0; c < 8; ++c) cube |= in[base + corner_offset[c]] << c;
        if (cube == 0 || cube == 255) continue;
        const internal::CubeCase& cc = table[cube];
        // Vertex ids 12 + j: a new vertex at the centroid of a loop's edge points.
        std::array<int, 4> centroid;
        for (int c = 0; c < cc.num_centroids; ++c) {
          Eigen::Vector3d sum = Eigen::Vector3d::Zero();
          int count = 0;
          for (int e = 0; e < 12; ++e) {
            if (!((cc.centroid_edges[c] >> e) & 1)) continue;
            sum += mesh.vertices[edge_vertex(base, e)];
            ++count;
          }
          centroid[c] = static_cast<int>(mesh.vertices.size());
          mesh.vertices.push_back(sum / count);
        }
        const auto vertex = [&](int id) {
          return id < 12 ? edge_vertex(base, id) : centroid[id - 12];
        };
        for (int t = 0; t < cc.num_triangles; ++t) {
          mesh.triangles.emplace_back(vertex(cc.triangles[t][0]), vertex(cc.triangles[t][1]),
                                      vertex(cc.triangles[t][2]));
        }
      }
    }
  }
  return mesh;
}

bool IsClosedOriented(const TriangleMesh& mesh) {
  // Count each directed edge; closed and oriented iff every directed edge occurs
  // once and its reverse occurs once.
  std::unordered_map<int64_t, int> directed;
  directed.reserve(mesh.triangles.size() * 3);
  const int64_t nv = static_cast<int64_t>(mesh.vertices.size());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int e = 0; e < 3; ++e) {
      const int a = t[e], b = t[(e + 1) % 3];
      if (a == b) return false;
      if (++directed[a * nv + b] > 1) return false;
    }
  }
  for (const auto& [key, count] : directed) {
    const int64_t a = key / nv, b = key % nv;
    const auto it = directed.find(b * nv + a);
    if (it == directed.end() || it->second != 1) return false;
  }
  return !mesh.triangles.empty();
}

}  // namespace stowsim::perception
