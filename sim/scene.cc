#include "sim/scene.h"

namespace stowsim::sim {

int RejectionCounts::Total() const {
  int total = 0;
  for (const auto& [reason, n] : by_reason) total += n;
  return total;
}

Eigen::Vector3f Scene::WallColor(WallFace face) {
  // Fabric blue-grey, each face a slightly different shade so faces read apart.
  switch (face) {
    case WallFace::kLeft:
      return {0.30f, 0.42f, 0.62f};
    case WallFace::kRight:
      return {0.28f, 0.40f, 0.58f};
    case WallFace::kTop:
      return {0.34f, 0.46f, 0.66f};
    case WallFace::kBottom:
      return {0.45f, 0.45f, 0.48f};
    case WallFace::kBack:
      return {0.25f, 0.36f, 0.55f};
  }
  return {0.5f, 0.5f, 0.5f};
}

Eigen::Vector3f Scene::LipColor() { return {0.80f, 0.72f, 0.20f}; }

std::vector<RenderMesh> SceneRenderMeshes(const Scene& scene, std::vector<TriangleMesh>* storage) {
  storage->clear();
  storage->reserve(kNumWallFaces + 1 + scene.items.size());
  std::vector<RenderMesh> out;
  for (int f = 0; f < kNumWallFaces; ++f) {
    storage->push_back(scene.walls[f]);
    out.push_back({nullptr, Scene::WallColor(static_cast<WallFace>(f)),
                   static_cast<uint8_t>(WallMaskId(static_cast<WallFace>(f)))});
  }
  storage->push_back(scene.lip);
  out.push_back({nullptr, Scene::LipColor(), static_cast<uint8_t>(kMaskLip)});
  for (size_t i = 0; i < scene.items.size(); ++i) {
    storage->push_back(scene.items[i].MeshInB());
    out.push_back({nullptr, scene.items[i].color, static_cast<uint8_t>(kFirstItemId + i)});
  }
  for (size_t k = 0; k < out.size(); ++k) out[k].mesh = &(*storage)[k];
  return out;
}

}  // namespace stowsim::sim
