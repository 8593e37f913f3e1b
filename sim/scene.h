#pragma once
/// @file A settled scene: the pod with its fabric walls, the items, the camera.
///
/// Everything is in the bin frame B (DESIGN.md §3), SI units.

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/geometry.h"
#include "sim/depth_noise.h"
#include "sim/pod.h"
#include "sim/renderer.h"

namespace stowsim::sim {

struct SceneItem {
  std::string family;
  std::string mesh_path;   ///< the mesh file (fitted to the unit box on load)
  Eigen::Vector3d scale;   ///< item size along its own axes (m)
  Eigen::Isometry3d X_BI;  ///< pose of the item frame I (unit-box centre) in B
  double mass = 0;         ///< kg
  double friction = 0;
  Eigen::Vector3f color{0.7f, 0.7f, 0.7f};
  double volume = 0;    ///< m^3
  TriangleMesh mesh_I;  ///< the scaled mesh in I (not stored on disk: mesh + scale)

  TriangleMesh MeshInB() const { return mesh_I.Transformed(X_BI); }
};

/// Why scene attempts were thrown away and resampled.
struct RejectionCounts {
  std::map<std::string, int> by_reason;
  int Total() const;
};

struct Scene {
  std::string family;  ///< the config's name
  uint64_t seed = 0;
  PodGeometry pod;
  /// Settled wall surfaces in WallFace order; each an n x n grid whose triangles face into the bin.
  std::array<TriangleMesh, kNumWallFaces> walls;
  TriangleMesh lip;
  std::vector<SceneItem> items;
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  Light light;
  double gcu = 0;  ///< total item volume / interior volume

  // How it was made.
  int attempts = 0;
  RejectionCounts rejections;
  int settle_steps = 0;
  double max_penetration = 0;  ///< deepest item penetration found (m), >= 0
  /// Largest distance of a wall node from its nominal plane, per face (m).
  std::array<double, kNumWallFaces> wall_deviation{};

  /// Colour used for each wall face, the lip and the background when rendering.
  static Eigen::Vector3f WallColor(WallFace face);
  static Eigen::Vector3f LipColor();
};

/// The meshes of a scene in render order with their mask ids (walls, lip, items)
/// and their looks: fabric walls, a plastic floor and lip, and items textured
/// by family (SurfaceLook) with texture frame I. Texture seeds derive from
/// scene.seed (Rng::DeriveSeed, one stream per wall face and per item index),
/// so a scene renders the same on every run. The returned RenderMesh pointers
/// point into `storage`.
std::vector<RenderMesh> SceneRenderMeshes(const Scene& scene, std::vector<TriangleMesh>* storage);

/// Renders the scene's one camera view. `noisy` applies the config's depth-noise
/// model (seeded from the scene seed); otherwise depth is noise-free.
RenderOutput RenderScene(const Scene& scene, Renderer* renderer, const DepthNoiseConfig& noise,
                         bool noisy);

/// The mesh of an item made from the file `mesh_path` at size `scale` (m, along
/// its own axes), in its frame I: the file's mesh fitted to the unit box, then
/// scaled; what SceneItem::mesh_I holds. The file is read once per process.
/// Throws InputError for an unreadable or degenerate mesh.
TriangleMesh ItemMeshFromFile(const std::string& mesh_path, const Eigen::Vector3d& scale);

}  // namespace stowsim::sim
