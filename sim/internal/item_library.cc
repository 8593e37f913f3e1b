#include "sim/internal/item_library.h"

#include <map>
#include <memory>
#include <mutex>

#include "core/errors.h"
#include "io/mesh/mesh_io.h"

namespace stowsim::sim::internal {

const UnitMesh& GetUnitMesh(const std::string& path) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<UnitMesh>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(path);
  if (it != cache.end()) return *it->second;

  TriangleMesh mesh = io::LoadMesh(path);
  const Eigen::AlignedBox3d box = mesh.Bounds();
  const Eigen::Vector3d extent = box.sizes();
  if (extent.minCoeff() < 1e-9 * std::max(1.0, extent.maxCoeff())) {
    ThrowInputError(path, "bounding box", "flat", "an item mesh must have volume in x, y and z");
  }
  const Eigen::Vector3d center = box.center();
  for (auto& v : mesh.vertices) v = (v - center).cwiseQuotient(extent);
  auto unit = std::make_unique<UnitMesh>();
  unit->volume = mesh.Volume();
  if (unit->volume < 0) {
    // Inward-wound file: flip every triangle so volume and rendering agree.
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
    unit->volume = -unit->volume;
  }
  if (unit->volume < 1e-3) {
    ThrowInputError(path, "volume", std::to_string(unit->volume),
                    "an item mesh must be closed (its volume fills >= 0.1 % of its box)");
  }
  unit->mesh = std::move(mesh);
  return *cache.emplace(path, std::move(unit)).first->second;
}

}  // namespace stowsim::sim::internal
