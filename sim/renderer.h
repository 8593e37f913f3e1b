#pragma once
/// @file Off-screen RGB-D and instance-mask rendering with OSMesa (llvmpipe).
///
/// Meshes are given in the bin frame B. The camera follows core/camera.h
/// (OpenCV convention); X_BC is the pose of the camera C in B. Rendering uses
/// vertex buffers and GLSL shaders on an OSMesa core-profile context; depth is
/// read back as floats and converted to metric depth here.

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/geometry.h"

namespace stowsim::sim {

/// How a mesh's surface is shaded. kFlat is one colour with diffuse light only;
/// the others are procedural textures (sim/internal/surface_shaders.h) drawn
/// from RenderMesh::texture_seed, with a mild Blinn-Phong highlight.
enum class SurfaceLook : int {
  kFlat = 0,       ///< RenderMesh::color, diffuse only
  kPrintedBox,     ///< coloured packaging: stripes, title lettering, a label with text and barcode
  kCardboard,      ///< brown board with fibre noise, packing tape, a shipping label
  kGlossyPlastic,  ///< polybag or pouch: wrinkled print under a glossy film
  kBookCover,      ///< matte paper: a colour band, title and author lines
  kPlainMatte,     ///< plain colour with faint mottling
  kFabric,         ///< woven fabric: crossing threads and low-frequency mottling
  kPlastic,        ///< smooth moulded plastic
};

/// One element to draw: its triangles in B, how its surface looks, its mask id.
///
/// Texture coordinates are positions p_O in the texture frame O (pose X_BO in
/// B), so a texture moves with its mesh; each face reads the two axes of O other
/// than its normal's dominant one, so faces differ. Depth and mask do not depend
/// on the look.
struct RenderMesh {
  const TriangleMesh* mesh = nullptr;       ///< not owned; vertices in B
  Eigen::Vector3f color{0.7f, 0.7f, 0.7f};  ///< base colour, linear RGB in [0, 1]
  uint8_t id = 0;                           ///< written to the mask; 0 is reserved for background
  SurfaceLook look = SurfaceLook::kFlat;
  uint32_t texture_seed = 0;                               ///< draws the look's layout and noise
  Eigen::Isometry3d X_BO = Eigen::Isometry3d::Identity();  ///< texture frame O in B
  /// Size of the textured object along the axes of O (m), centred on O's
  /// origin; labels are laid out on its faces. Zero for unbounded surfaces.
  Eigen::Vector3f size_O = Eigen::Vector3f::Zero();
};

/// A directional light plus ambient term, directions in B.
struct Light {
  Eigen::Vector3d direction_B{1.0, -0.3, -0.6};  ///< direction the light travels
  double intensity = 0.85;                       ///< diffuse scale
  double ambient = 0.25;
};

/// One rendered view.
struct RenderOutput {
  cv::Mat rgb;    ///< CV_8UC3, BGR order (OpenCV), row 0 at the top
  cv::Mat depth;  ///< CV_32FC1, metres along the optical axis; 0 where nothing was hit
  cv::Mat mask;   ///< CV_8UC1, RenderMesh::id of the visible element; 0 background
};

/// Rendering (llvmpipe) and image processing (OpenCV) thread counts for the
/// renderers made after the call. Outputs do not depend on it; only speed does.
void SetRenderThreads(int threads);

/// Owns one OSMesa context. Not thread-safe: use one Renderer per thread.
class Renderer {
 public:
  /// Creates a context for images of the given size. Throws std::runtime_error
  /// if OSMesa cannot create a core-profile context.
  Renderer(int width, int height);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Renders the meshes from camera X_BC. `intrinsics.width/height` must equal
  /// the size given at construction (std::invalid_argument otherwise).
  /// Depth between near_m and far_m is kept; outside it reads as 0.
  RenderOutput Render(const std::vector<RenderMesh>& meshes, const CameraIntrinsics& intrinsics,
                      const Eigen::Isometry3d& X_BC, const Light& light, double near_m = 0.05,
                      double far_m = 3.0);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stowsim::sim
