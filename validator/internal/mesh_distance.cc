#include "validator/internal/mesh_distance.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

namespace stowsim::validator::internal {
namespace {

constexpr int kLeafSize = 4;
constexpr int kMaxStack = 96;

double BoxSqDistance(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d =
      (box.min() - p).cwiseMax(Eigen::Vector3d::Zero()).cwiseMax(p - box.max());
  return d.squaredNorm();
}

/// Interior angle at vertex `at` of the triangle (at, u, v).
double AngleAt(const Eigen::Vector3d& at, const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  const Eigen::Vector3d e0 = u - at, e1 = v - at;
  return std::atan2(e0.cross(e1).norm(), e0.dot(e1));
}

/// A mesh with the vertices that coincide exactly welded (welded indices follow
/// first appearance) and its zero-area triangles dropped, with each triangle's
/// unit normal.
struct WeldedMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<Eigen::Vector3d> face_normals;
};

/// The index of each input vertex in `welded` (which it fills).
std::vector<int> WeldVertices(const TriangleMesh& mesh, std::vector<Eigen::Vector3d>* welded) {
  // (Sorted index arrays instead of ordered maps: reconstructed meshes have tens
  // of thousands of triangles, and the maps' allocations dominated the build.)
  const size_t num_input = mesh.vertices.size();
  std::vector<int> by_position(num_input);
  std::iota(by_position.begin(), by_position.end(), 0);
  const auto position_less = [&](int a, int b) {
    const Eigen::Vector3d& u = mesh.vertices[a];
    const Eigen::Vector3d& v = mesh.vertices[b];
    if (u.x() != v.x()) return u.x() < v.x();
    if (u.y() != v.y()) return u.y() < v.y();
    if (u.z() != v.z()) return u.z() < v.z();
    return a < b;
  };
  std::sort(by_position.begin(), by_position.end(), position_less);
  std::vector<int> first_of(num_input);  // the first input index at the same position
  for (size_t r = 0; r < num_input; ++r) {
    const int i = by_position[r];
    const bool same = r > 0 && mesh.vertices[by_position[r - 1]] == mesh.vertices[i];
    first_of[i] = same ? first_of[by_position[r - 1]] : i;
  }
  std::vector<int> remap(num_input);
  for (size_t i = 0; i < num_input; ++i) {
    if (first_of[i] == static_cast<int>(i)) {
      remap[i] = static_cast<int>(welded->size());
      welded->push_back(mesh.vertices[i]);
    } else {
      remap[i] = remap[first_of[i]];
    }
  }
  return remap;
}

WeldedMesh Weld(const TriangleMesh& mesh) {
  WeldedMesh out;
  const std::vector<int> remap = WeldVertices(mesh, &out.vertices);
  const std::vector<Eigen::Vector3d>& vertices = out.vertices;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3i w(remap[t[0]], remap[t[1]], remap[t[2]]);
    if (w[0] == w[1] || w[1] == w[2] || w[2] == w[0]) continue;
    const Eigen::Vector3d n =
        (vertices[w[1]] - vertices[w[0]]).cross(vertices[w[2]] - vertices[w[0]]);
    const double scale = std::max({(vertices[w[1]] - vertices[w[0]]).squaredNorm(),
                                   (vertices[w[2]] - vertices[w[0]]).squaredNorm(), 1e-300});
    if (n.norm() <= 1e-12 * scale) continue;  // zero-area sliver: no direction of its own
    out.triangles.push_back(w);
    out.face_normals.push_back(n.normalized());
  }
  return out;
}

/// Per edge slot (triangle k's slot 3k + e runs t[e] -> t[e+1]): the edge's
/// pseudonormal and whether it is defective; and which vertices touch a
/// defective edge.
struct EdgeNormals {
  std::vector<Eigen::Vector3d> slot_normal;
  std::vector<uint8_t> slot_defective;
  std::vector<bool> defective_vertex;
};

EdgeNormals ComputeEdgeNormals(const WeldedMesh& mesh) {
  // Slots are grouped by undirected edge, ties in triangle order, so each
  // edge's faces are summed in triangle order. An edge is defective unless
  // exactly two oppositely wound triangles share it (a hole's rim, a
  // non-manifold or inconsistently wound edge): its group is then two slots of
  // opposite direction.
  const std::vector<Eigen::Vector3i>& triangles = mesh.triangles;
  const std::vector<Eigen::Vector3d>& face_normals = mesh.face_normals;
  const auto key = [](int i, int j) {
    return (static_cast<uint64_t>(static_cast<uint32_t>(i)) << 32) | static_cast<uint32_t>(j);
  };
  const size_t num_edges = 3 * triangles.size();
  std::vector<std::pair<uint64_t, int>> keyed(num_edges);  // (undirected edge, slot)
  for (size_t k = 0; k < triangles.size(); ++k) {
    for (int e = 0; e < 3; ++e) {
      const int i = triangles[k][e], j = triangles[k][(e + 1) % 3];
      keyed[3 * k + e] = {key(std::min(i, j), std::max(i, j)), static_cast<int>(3 * k + e)};
    }
  }
  std::sort(keyed.begin(), keyed.end());
  const auto from = [&](int slot) { return triangles[slot / 3][slot % 3]; };
  EdgeNormals out;
  out.slot_normal.resize(num_edges);
  out.slot_defective.resize(num_edges);
  out.defective_vertex.assign(mesh.vertices.size(), false);
  for (size_t r = 0; r < num_edges;) {
    const uint64_t edge = keyed[r].first;
    size_t end = r + 1;
    Eigen::Vector3d sum = face_normals[keyed[r].second / 3];
    for (; end < num_edges && keyed[end].first == edge; ++end) {
      sum += face_normals[keyed[end].second / 3];
    }
    const Eigen::Vector3d normal = sum.normalized();
    const bool defective = end - r != 2 || from(keyed[r].second) == from(keyed[r + 1].second);
    for (size_t q = r; q < end; ++q) {
      out.slot_normal[keyed[q].second] = normal;
      out.slot_defective[keyed[q].second] = defective;
    }
    if (defective) {
      out.defective_vertex[edge >> 32] = out.defective_vertex[edge & 0xffffffffu] = true;
    }
    r = end;
  }
  return out;
}

/// Pseudonormals at vertices (not normalised): their faces' normals weighted by angle.
std::vector<Eigen::Vector3d> VertexNormals(const WeldedMesh& mesh) {
  const std::vector<Eigen::Vector3d>& vertices = mesh.vertices;
  std::vector<Eigen::Vector3d> vertex_normal(vertices.size(), Eigen::Vector3d::Zero());
  for (size_t k = 0; k < mesh.triangles.size(); ++k) {
    const Eigen::Vector3i& t = mesh.triangles[k];
    for (int e = 0; e < 3; ++e) {
      vertex_normal[t[e]] +=
          AngleAt(vertices[t[e]], vertices[t[(e + 1) % 3]], vertices[t[(e + 2) % 3]]) *
          mesh.face_normals[k];
    }
  }
  return vertex_normal;
}

}  // namespace

TriangleClosest ClosestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Voronoi-region classification, Ericson §5.1.5.
  TriangleClosest out;
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) {
    out.point = a;
    out.feature = TriangleFeature::kVertexA;
  } else {
    const Eigen::Vector3d bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    const double vc = d1 * d4 - d3 * d2;
    if (d3 >= 0 && d4 <= d3) {
      out.point = b;
      out.feature = TriangleFeature::kVertexB;
    } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
      out.point = a + ab * (d1 / (d1 - d3));
      out.feature = TriangleFeature::kEdgeAB;
    } else {
      const Eigen::Vector3d cp = p - c;
      const double d5 = ab.dot(cp), d6 = ac.dot(cp);
      const double vb = d5 * d2 - d1 * d6;
      const double va = d3 * d6 - d5 * d4;
      if (d6 >= 0 && d5 <= d6) {
        out.point = c;
        out.feature = TriangleFeature::kVertexC;
      } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        out.point = a + ac * (d2 / (d2 - d6));
        out.feature = TriangleFeature::kEdgeCA;
      } else if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
        out.point = b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
        out.feature = TriangleFeature::kEdgeBC;
      } else {
        const double denom = 1.0 / (va + vb + vc);
        out.point = a + ab * (vb * denom) + ac * (vc * denom);
        out.feature = TriangleFeature::kFace;
      }
    }
  }
  out.sq_distance = (p - out.point).squaredNorm();
  return out;
}

MeshDistance::MeshDistance(const TriangleMesh& mesh, SignMode mode) : mode_(mode) {
  const WeldedMesh welded = Weld(mesh);
  const std::vector<Eigen::Vector3d>& vertices = welded.vertices;
  const std::vector<Eigen::Vector3i>& triangles = welded.triangles;
  const std::vector<Eigen::Vector3d>& face_normals = welded.face_normals;
  const EdgeNormals edges = ComputeEdgeNormals(welded);
  const std::vector<Eigen::Vector3d>& slot_edge_normal = edges.slot_normal;
  const std::vector<uint8_t>& slot_defective = edges.slot_defective;
  const std::vector<bool>& defective_vertex = edges.defective_vertex;
  const std::vector<Eigen::Vector3d> vertex_normal = VertexNormals(welded);
  watertight_ = !triangles.empty() && std::none_of(defective_vertex.begin(), defective_vertex.end(),
                                                   [](bool b) { return b; });

  tris_.resize(triangles.size());
  std::vector<Eigen::Vector3d> centroids(triangles.size());
  for (size_t k = 0; k < triangles.size(); ++k) {
    const Eigen::Vector3i& t = triangles[k];
    Triangle& tri = tris_[k];
    tri.a = vertices[t[0]];
    tri.b = vertices[t[1]];
    tri.c = vertices[t[2]];
    tri.normal[static_cast<int>(TriangleFeature::kFace)] = face_normals[k];
    tri.plane_offset = face_normals[k].dot(tri.a);
    tri.normal[static_cast<int>(TriangleFeature::kEdgeAB)] = slot_edge_normal[3 * k];
    tri.normal[static_cast<int>(TriangleFeature::kEdgeBC)] = slot_edge_normal[3 * k + 1];
    tri.normal[static_cast<int>(TriangleFeature::kEdgeCA)] = slot_edge_normal[3 * k + 2];
    tri.normal[static_cast<int>(TriangleFeature::kVertexA)] = vertex_normal[t[0]].normalized();
    tri.normal[static_cast<int>(TriangleFeature::kVertexB)] = vertex_normal[t[1]].normalized();
    tri.normal[static_cast<int>(TriangleFeature::kVertexC)] = vertex_normal[t[2]].normalized();
    const auto flag = [&](TriangleFeature f, bool on) {
      if (on) tri.defective |= static_cast<uint8_t>(1u << static_cast<int>(f));
    };
    flag(TriangleFeature::kEdgeAB, slot_defective[3 * k]);
    flag(TriangleFeature::kEdgeBC, slot_defective[3 * k + 1]);
    flag(TriangleFeature::kEdgeCA, slot_defective[3 * k + 2]);
    flag(TriangleFeature::kVertexA, defective_vertex[t[0]]);
    flag(TriangleFeature::kVertexB, defective_vertex[t[1]]);
    flag(TriangleFeature::kVertexC, defective_vertex[t[2]]);
    centroids[k] = (tri.a + tri.b + tri.c) / 3;
    bounds_.extend(tri.a).extend(tri.b).extend(tri.c);
  }
  if (tris_.empty()) return;
  BuildHierarchy(centroids);
}

void MeshDistance::BuildHierarchy(const std::vector<Eigen::Vector3d>& centroids) {
  std::vector<int> order(tris_.size());
  std::iota(order.begin(), order.end(), 0);
  nodes_.reserve(2 * tris_.size() / kLeafSize + 2);
  nodes_.emplace_back();
  struct Range {
    int node, begin, end;
  };
  std::vector<Range> todo = {{0, 0, static_cast<int>(tris_.size())}};
  while (!todo.empty()) {
    const Range r = todo.back();
    todo.pop_back();
    Eigen::AlignedBox3d box, centroid_box;
    for (int i = r.begin; i < r.end; ++i) {
      const Triangle& tri = tris_[order[i]];
      box.extend(tri.a).extend(tri.b).extend(tri.c);
      centroid_box.extend(centroids[order[i]]);
    }
    nodes_[r.node].box = box;
    if (r.end - r.begin <= kLeafSize) {
      nodes_[r.node].first = r.begin;
      nodes_[r.node].count = r.end - r.begin;
      continue;
    }
    int axis = 0;
    centroid_box.sizes().maxCoeff(&axis);
    const int mid = (r.begin + r.end) / 2;
    std::nth_element(order.begin() + r.begin, order.begin() + mid, order.begin() + r.end,
                     [&](int i, int j) { return centroids[i][axis] < centroids[j][axis]; });
    const int left = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    nodes_.emplace_back();
    nodes_[r.node].first = left;
    nodes_[r.node].count = 0;
    todo.push_back({left, r.begin, mid});
    todo.push_back({left + 1, mid, r.end});
  }
  std::vector<Triangle> sorted(tris_.size());
  for (size_t i = 0; i < order.size(); ++i) sorted[i] = tris_[order[i]];
  tris_ = std::move(sorted);
}

void MeshDistance::Test(int t, const Eigen::Vector3d& p, MeshClosest* best) const {
  const Triangle& tri = tris_[t];
  // The plane bounds the triangle's distance from below: a cheap rejection.
  const double height = tri.normal[0].dot(p) - tri.plane_offset;
  if (height * height >= best->sq_distance) return;
  const TriangleClosest c = ClosestPointOnTriangle(p, tri.a, tri.b, tri.c);
  if (c.sq_distance < best->sq_distance) {
    best->sq_distance = c.sq_distance;
    best->point = c.point;
    best->triangle = t;
    best->feature = c.feature;
  }
}

MeshClosest MeshDistance::Nearest(const Eigen::Vector3d& p, int hint) const {
  return NearestWithin(p, hint, std::numeric_limits<double>::infinity());
}

MeshClosest MeshDistance::NearestWithin(const Eigen::Vector3d& p, int hint,
                                        double max_sq_distance) const {
  assert(!tris_.empty());
  MeshClosest best;
  best.sq_distance = max_sq_distance;
  if (hint >= 0 && hint < num_triangles()) Test(hint, p, &best);
  int stack[kMaxStack];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (BoxSqDistance(node.box, p) >= best.sq_distance) continue;
    if (node.count > 0) {
      for (int t = node.first; t < node.first + node.count; ++t) Test(t, p, &best);
      continue;
    }
    const int left = node.first, right = left + 1;
    const double dl = BoxSqDistance(nodes_[left].box, p);
    const double dr = BoxSqDistance(nodes_[right].box, p);
    assert(top + 2 <= kMaxStack);
    // Push the farther child first so the nearer one is searched first.
    if (dl <= dr) {
      if (dr < best.sq_distance) stack[top++] = right;
      if (dl < best.sq_distance) stack[top++] = left;
    } else {
      if (dl < best.sq_distance) stack[top++] = left;
      if (dr < best.sq_distance) stack[top++] = right;
    }
  }
  return best;
}

double MeshDistance::Sign(const Eigen::Vector3d& p, const MeshClosest& c) const {
  if (c.sq_distance == 0) return 0;
  const Triangle& tri = tris_[c.triangle];
  const int feature = static_cast<int>(c.feature);
  if (mode_ == SignMode::kClosed && (tri.defective >> feature) & 1) {
    return WindingNumber(p) > 0.5 ? -1 : 1;
  }
  const double s = (p - c.point).dot(tri.normal[feature]);
  return s < 0 ? -1 : 1;
}

double MeshDistance::SignedDistance(const Eigen::Vector3d& p, int hint, int* triangle) const {
  const MeshClosest c = Nearest(p, hint);
  if (triangle != nullptr) *triangle = c.triangle;
  return Sign(p, c) * std::sqrt(c.sq_distance);
}

Eigen::Vector3d MeshDistance::Gradient(const Eigen::Vector3d& p, const MeshClosest& c,
                                       double sign) const {
  if (c.sq_distance > 1e-24) return sign * (p - c.point) / std::sqrt(c.sq_distance);
  return tris_[c.triangle].normal[static_cast<int>(c.feature)];
}

double MeshDistance::WindingNumber(const Eigen::Vector3d& p) const {
  // Sum of signed solid angles (Van Oosterom & Strackee 1983) over 4 pi.
  double total = 0;
  for (const Triangle& tri : tris_) {
    const Eigen::Vector3d a = tri.a - p, b = tri.b - p, c = tri.c - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double det = a.dot(b.cross(c));
    const double div = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2 * std::atan2(det, div);
  }
  return total / (4 * M_PI);
}

}  // namespace stowsim::validator::internal
