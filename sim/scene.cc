#include "sim/scene.h"

#include <filesystem>

#include "core/rng.h"
#include "sim/internal/item_library.h"

namespace stowsim::sim {
namespace {

// Rng::DeriveSeed streams of the texture seeds: item i uses kItemTextureStream + i,
// wall face f kWallTextureStream + f (far apart, so the ranges never meet).
constexpr uint64_t kItemTextureStream = 0x7465780000000000ULL;  // "tex" << 40
constexpr uint64_t kWallTextureStream = 0x7761000000000000ULL;  // "wa" << 48
constexpr uint64_t kLipTextureStream = 0x6c69000000000000ULL;   // "li" << 48
// The depth-noise stream of RenderScene.
constexpr uint64_t kNoiseStream = 0x6e6f697365ULL;  // "noise"

uint32_t TextureSeed(uint64_t scene_seed, uint64_t stream) {
  return static_cast<uint32_t>(Rng::DeriveSeed(scene_seed, stream) >> 32);
}

// The look of an item, by the mesh it is made from (so every family made of
// a mesh looks alike, whatever the config calls it): books look like books,
// bags are glossy; boxes are printed packaging or plain cardboard, as the
// seed picks.
SurfaceLook ItemLook(const std::string& mesh_path, uint32_t seed) {
  const std::string mesh = std::filesystem::path(mesh_path).stem().string();
  if (mesh == "book") return SurfaceLook::kBookCover;
  if (mesh == "polybag" || mesh == "pouch") return SurfaceLook::kGlossyPlastic;
  if (mesh == "box") {
    return (seed & 1u) != 0u ? SurfaceLook::kCardboard : SurfaceLook::kPrintedBox;
  }
  if (mesh == "bottle" || mesh == "cylinder") {
    return (seed & 1u) != 0u ? SurfaceLook::kGlossyPlastic : SurfaceLook::kPrintedBox;
  }
  // Other meshes (rocks, wedges, meshes of other configs) take any item look.
  constexpr SurfaceLook kAny[] = {SurfaceLook::kPrintedBox, SurfaceLook::kCardboard,
                                  SurfaceLook::kGlossyPlastic, SurfaceLook::kPlainMatte,
                                  SurfaceLook::kPlainMatte};
  return kAny[seed % 5u];
}

}  // namespace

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
    const auto face = static_cast<WallFace>(f);
    RenderMesh wall{nullptr, Scene::WallColor(face), static_cast<uint8_t>(WallMaskId(face))};
    // The floor is moulded plastic; the other faces are fabric.
    wall.look = face == WallFace::kBottom ? SurfaceLook::kPlastic : SurfaceLook::kFabric;
    wall.texture_seed = TextureSeed(scene.seed, kWallTextureStream + f);
    out.push_back(wall);
  }
  storage->push_back(scene.lip);
  RenderMesh lip{nullptr, Scene::LipColor(), static_cast<uint8_t>(kMaskLip)};
  lip.look = SurfaceLook::kPlastic;
  lip.texture_seed = TextureSeed(scene.seed, kLipTextureStream);
  out.push_back(lip);
  for (size_t i = 0; i < scene.items.size(); ++i) {
    const SceneItem& item = scene.items[i];
    storage->push_back(item.MeshInB());
    RenderMesh mesh{nullptr, item.color, static_cast<uint8_t>(kFirstItemId + i)};
    mesh.texture_seed = TextureSeed(scene.seed, kItemTextureStream + i);
    mesh.look = ItemLook(item.mesh_path, mesh.texture_seed);
    mesh.X_BO = item.X_BI;
    mesh.size_O = item.scale.cast<float>();
    out.push_back(mesh);
  }
  for (size_t k = 0; k < out.size(); ++k) out[k].mesh = &(*storage)[k];
  return out;
}

RenderOutput RenderScene(const Scene& scene, Renderer* renderer, const DepthNoiseConfig& noise,
                         bool noisy) {
  std::vector<TriangleMesh> storage;
  const std::vector<RenderMesh> meshes = SceneRenderMeshes(scene, &storage);
  RenderOutput out = renderer->Render(meshes, scene.intrinsics, scene.X_BC, scene.light);
  if (noisy && noise.enabled) {
    out.depth = ApplyDepthNoise(out.depth, scene.intrinsics, noise,
                                Rng::DeriveSeed(scene.seed, kNoiseStream));
  }
  return out;
}

TriangleMesh ItemMeshFromFile(const std::string& mesh_path, const Eigen::Vector3d& scale) {
  return internal::GetUnitMesh(mesh_path).mesh.Scaled(scale);
}

}  // namespace stowsim::sim
