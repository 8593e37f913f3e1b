#include "perception/internal/p2_mc_tables.h"

#include <cassert>

#include <Eigen/Geometry>

namespace stowsim::perception::internal {
namespace {

Eigen::Vector3d CornerPosition(int c) { return Eigen::Vector3d(c & 1, (c >> 1) & 1, (c >> 2) & 1); }

/// The edge joining corners a and b (they differ in exactly one bit).
int EdgeBetween(int a, int b) {
  const int diff = a ^ b;
  const int axis = diff == 1 ? 0 : (diff == 2 ? 1 : 2);
  const int lo = a & ~diff;
  // m = rank of `lo` among the four corners with bit `axis` clear.
  int m = 0;
  for (int c = 0; c < lo; ++c) {
    if (!(c & diff)) ++m;
  }
  return 4 * axis + m;
}

/// The two faces holding edge e, as bits 2 * axis + side of a 6-bit set.
int EdgeFaces(int e) {
  const int axis = e / 4;
  const int corner = CubeEdgeCorners(e)[0];
  int faces = 0;
  for (int b = 0; b < 3; ++b) {
    if (b != axis) faces |= 1 << (2 * b + ((corner >> b) & 1));
  }
  return faces;
}

CubeCase BuildCase(int mask) {
  const auto inside = [mask](int c) { return (mask >> c) & 1; };
  // next[e] = the edge that follows edge e along a surface loop, -1 if unset.
  std::array<int, 12> next;
  next.fill(-1);
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const int b = (axis + 1) % 3, c = (axis + 2) % 3;
      // Face corners in cyclic order over the (b, c) bits.
      std::array<int, 4> q;
      const int base = side << axis;
      q[0] = base;
      q[1] = base | (1 << b);
      q[2] = base | (1 << b) | (1 << c);
      q[3] = base | (1 << c);
      Eigen::Vector3d normal = Eigen::Vector3d::Zero();
      normal[axis] = side ? 1.0 : -1.0;
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (int k = 0; k < 4; ++k) centre += CornerPosition(q[k]) / 4;
      // Segments as (edge, edge, direction from outside towards inside on the face).
      struct Segment {
        int e0, e1;
        Eigen::Vector3d towards_inside;
      };
      std::array<Segment, 2> segments;
      int num_segments = 0;
      int crossings = 0;
      for (int k = 0; k < 4; ++k) crossings += inside(q[k]) != inside(q[(k + 1) % 4]);
      if (crossings == 0) continue;
      if (crossings == 4) {
        // Ambiguous face: cut around each inside corner, keeping them apart.
        for (int k = 0; k < 4; ++k) {
          if (!inside(q[k])) continue;
          segments[num_segments++] = {EdgeBetween(q[(k + 3) % 4], q[k]),
                                      EdgeBetween(q[k], q[(k + 1) % 4]),
                                      CornerPosition(q[k]) - centre};
        }
      } else {
        int found[2], n = 0;
        Eigen::Vector3d in_c = Eigen::Vector3d::Zero(), out_c = Eigen::Vector3d::Zero();
        int n_in = 0;
        for (int k = 0; k < 4; ++k) {
          if (inside(q[k]) != inside(q[(k + 1) % 4]))
            found[n++] = EdgeBetween(q[k], q[(k + 1) % 4]);
          if (inside(q[k])) {
            in_c += CornerPosition(q[k]);
            ++n_in;
          } else {
            out_c += CornerPosition(q[k]);
          }
        }
        assert(n == 2);
        segments[num_segments++] = {found[0], found[1], in_c / n_in - out_c / (4 - n_in)};
      }
      for (int s = 0; s < num_segments; ++s) {
        const auto mid = [](int e) -> Eigen::Vector3d {
          const std::array<int, 2> cs = CubeEdgeCorners(e);
          return (CornerPosition(cs[0]) + CornerPosition(cs[1])) / 2;
        };
        int from = segments[s].e0, to = segments[s].e1;
        // Orient so that, seen from outside the cube, the inside lies to the left.
        if (normal.cross(mid(to) - mid(from)).dot(segments[s].towards_inside) < 0)
          std::swap(from, to);
        assert(next[from] == -1);
        next[from] = to;
      }
    }
  }
  // Chain into loops. The traced loop winds with its normal pointing inside, so
  // each fan triangle is reversed.
  CubeCase out;
  std::array<bool, 12> used{};
  for (int start = 0; start < 12; ++start) {
    if (next[start] < 0 || used[start]) continue;
    int loop[12], n = 0;
    for (int e = start; !used[e]; e = next[e]) {
      assert(next[e] >= 0);
      used[e] = true;
      loop[n++] = e;
    }
    // A fan apex whose chords all join points on different faces.
    int apex = -1;
    for (int a = 0; a < n && apex < 0 && n > 3; ++a) {
      bool ok = true;
      for (int k = 0; k < n && ok; ++k) {
        if (k == a || k == (a + 1) % n || k == (a + n - 1) % n) continue;
        ok = (EdgeFaces(loop[a]) & EdgeFaces(loop[k])) == 0;
      }
      if (ok) apex = a;
    }
    if (n == 3) apex = 0;
    const auto add = [&out](int a, int b, int c) {
      out.triangles[out.num_triangles++] = {static_cast<int8_t>(a), static_cast<int8_t>(b),
                                            static_cast<int8_t>(c)};
    };
    if (apex >= 0) {
      for (int k = 1; k + 1 < n; ++k)
        add(loop[apex], loop[(apex + k + 1) % n], loop[(apex + k) % n]);
    } else {
      const int centroid = 12 + out.num_centroids;
      uint16_t edges = 0;
      for (int k = 0; k < n; ++k) edges |= 1 << loop[k];
      out.centroid_edges[out.num_centroids++] = edges;
      for (int k = 0; k < n; ++k) add(centroid, loop[(k + 1) % n], loop[k]);
    }
  }
  return out;
}

}  // namespace

std::array<int, 2> CubeEdgeCorners(int e) {
  const int axis = e / 4, m = e % 4;
  int seen = 0;
  for (int c = 0; c < 8; ++c) {
    if (c & (1 << axis)) continue;
    if (seen++ == m) return {c, c | (1 << axis)};
  }
  assert(false);
  return {0, 0};
}

const std::array<CubeCase, 256>& MarchingCubesTable() {
  static const std::array<CubeCase, 256> table = [] {
    std::array<CubeCase, 256> t;
    for (int mask = 0; mask < 256; ++mask) t[mask] = BuildCase(mask);
    return t;
  }();
  return table;
}

}  // namespace stowsim::perception::internal
