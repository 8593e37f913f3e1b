#pragma once
/// @file Item meshes loaded once per process and fitted to the unit box.

#include <string>

#include "core/geometry.h"

namespace stowsim::sim::internal {

/// A mesh file fitted to the unit box: bbox centred at the origin, each extent 1.
struct UnitMesh {
  TriangleMesh mesh;
  double volume = 0;  ///< of the unit-box mesh (m^3 per m^3 of scale product)
};

/// Loads `path` through assimp (LoadMesh), fits it to the unit box and caches
/// it; thread-safe. Throws InputError for unreadable or degenerate meshes.
const UnitMesh& GetUnitMesh(const std::string& path);

}  // namespace stowsim::sim::internal
