#pragma once
/// @file The marching-cubes case table (256 cases), generated once from a
/// face-consistent rule rather than typed in.
///
/// Cube corner c (0..7) sits at offset (c & 1, (c >> 1) & 1, (c >> 2) & 1).
/// Edge e = 4 * axis + m joins corner a (bit `axis` clear) to a | (1 << axis),
/// where a is the m-th corner (in increasing order) with that bit clear.
/// A corner is "inside" when its value is below the iso level; case bit c is
/// set when corner c is inside.
///
/// Each face's crossing segments are chosen from that face's four corners alone
/// (on an ambiguous face the inside corners are kept apart), so two cubes
/// sharing a face always agree and the surface has no cracks. Segments are
/// chained into loops and fanned into triangles wound counter-clockwise seen
/// from outside (the triangle normal points from inside to outside). A fan
/// never uses a chord between two points of one face (the neighbouring cube
/// might use the same chord and the edge would join four triangles); a loop
/// with no such fan gets an extra vertex at its centroid instead.

#include <array>
#include <cstdint>

namespace stowsim::perception::internal {

/// Triangles of one case, at most 12, each three vertex ids: 0..11 the point on
/// that edge, 12 + j the centroid of the points on the edges in centroid_edges[j].
struct CubeCase {
  int8_t num_triangles = 0;
  std::array<std::array<int8_t, 3>, 12> triangles{};
  int8_t num_centroids = 0;
  std::array<uint16_t, 4> centroid_edges{};  ///< bit e set: edge e's point is averaged
};

/// The 256-entry table, built on first use (thread-safe static initialisation).
const std::array<CubeCase, 256>& MarchingCubesTable();

/// The two corners joined by edge e.
std::array<int, 2> CubeEdgeCorners(int e);

}  // namespace stowsim::perception::internal
