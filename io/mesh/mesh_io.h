#pragma once
/// @file Mesh files in and out, through assimp.
///
/// Tested in tests/io/mesh_io_test.cc, tests/io/scene_io_test.cc (scene.ply) and
/// tests/validator/mesh_distance_test.cc.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/geometry.h"

namespace stowsim::io {

/// Loads every triangle of an OBJ, STL or PLY file (through assimp) into one
/// mesh, in the file's own units and frame, with duplicate vertices joined.
/// Throws InputError naming the file if it has another extension or is over
/// 64 MiB (both before assimp reads it), cannot be read, has no triangles, or
/// has non-finite coordinates.
TriangleMesh LoadMesh(const std::string& path);

/// One element of an exported scene: its triangles and a display colour.
struct ColoredMesh {
  const TriangleMesh* mesh = nullptr;       ///< not owned
  Eigen::Vector3f color{0.7f, 0.7f, 0.7f};  ///< RGB in [0, 1]
};

/// Writes the elements as one binary PLY with per-vertex colours (through
/// assimp's exporter), atomically. Throws std::runtime_error on failure.
void ExportPly(const std::string& path, const std::vector<ColoredMesh>& elements);

}  // namespace stowsim::io
