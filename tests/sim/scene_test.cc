// Rendering a generated default scene through SceneRenderMeshes: textures change
// colour only (depth and mask still agree with Bullet ray casts), they come from
// the scene seed (same seed, same bytes; another seed, other textures) and they
// have real contrast inside an item.
#include "sim/scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/renderer.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"
#include "tests/sim/testing/ray_cast.h"

namespace stowsim::sim {
namespace {

using testing::RayCast;
using testing::Reference;

constexpr uint64_t kSeed = 7;

const Scene& DefaultScene() {
  static const Scene* scene = new Scene(GenerateScene(
      LoadSceneConfig(std::string(STOWSIM_SOURCE_ROOT) + "/scenes/default.yaml"), kSeed));
  return *scene;
}

RenderOutput RenderWithSeed(const Scene& scene, uint64_t seed, const Light& light) {
  Scene reseeded = scene;
  reseeded.seed = seed;
  std::vector<TriangleMesh> storage;
  const std::vector<RenderMesh> meshes = SceneRenderMeshes(reseeded, &storage);
  Renderer renderer(scene.intrinsics.width, scene.intrinsics.height);
  return renderer.Render(meshes, scene.intrinsics, scene.X_BC, light);
}

bool SameBytes(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && a.isContinuous() && b.isContinuous() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

void WriteRgb(const std::string& name, const cv::Mat& rgb) {
  const std::string path = ::testing::TempDir() + name + ".png";
  cv::imwrite(path, rgb);
  std::cerr << "scene_test: wrote " << path << "\n";
}

TEST(SceneRenderMeshesTest, ItemsAreTexturedAndWallsAreFabric) {
  const Scene& scene = DefaultScene();
  std::vector<TriangleMesh> storage;
  const std::vector<RenderMesh> meshes = SceneRenderMeshes(scene, &storage);
  ASSERT_EQ(meshes.size(), kNumWallFaces + 1 + scene.items.size());
  ASSERT_GE(scene.items.size(), 2u);
  EXPECT_EQ(meshes[static_cast<int>(WallFace::kBack)].look, SurfaceLook::kFabric);
  EXPECT_EQ(meshes[static_cast<int>(WallFace::kBottom)].look, SurfaceLook::kPlastic);
  for (size_t i = 0; i < scene.items.size(); ++i) {
    const RenderMesh& item = meshes[kNumWallFaces + 1 + i];
    EXPECT_NE(item.look, SurfaceLook::kFlat) << "item " << i;
    EXPECT_TRUE(item.X_BO.isApprox(scene.items[i].X_BI)) << "item " << i;
    if (scene.items[i].family == "book") {
      EXPECT_EQ(item.look, SurfaceLook::kBookCover);
    }
  }
}

TEST(SceneRenderTest, TexturedDepthAndMaskMatchBulletRayCast) {
  const Scene& scene = DefaultScene();
  std::vector<TriangleMesh> storage;
  const std::vector<RenderMesh> meshes = SceneRenderMeshes(scene, &storage);
  Renderer renderer(scene.intrinsics.width, scene.intrinsics.height);
  const RenderOutput out = renderer.Render(meshes, scene.intrinsics, scene.X_BC, scene.light);
  const Reference ref = RayCast(meshes, scene.intrinsics, scene.X_BC, 3.0);
  // As in renderer_test: only pixel centres on a silhouette edge may differ
  // (rasteriser tie rules vs Bullet's edge tolerance), far fewer than 1 %.
  constexpr double kToleranceM = 1e-3;
  constexpr double kMinAgreement = 0.99;
  int depth_agree = 0;
  const int total = out.depth.rows * out.depth.cols;
  for (int v = 0; v < out.depth.rows; ++v) {
    for (int u = 0; u < out.depth.cols; ++u) {
      const float z = out.depth.at<float>(v, u);
      const float z_ref = ref.depth.at<float>(v, u);
      if ((z == 0) == (z_ref == 0) && std::abs(z - z_ref) <= kToleranceM) ++depth_agree;
    }
  }
  const int mask_agree = total - cv::countNonZero(out.mask != ref.mask);
  EXPECT_GE(static_cast<double>(depth_agree) / total, kMinAgreement) << depth_agree << "/" << total;
  EXPECT_GE(static_cast<double>(mask_agree) / total, kMinAgreement) << mask_agree << "/" << total;
  // Items are in view, so the check covers textured surfaces.
  EXPECT_GT(cv::countNonZero(out.mask >= kFirstItemId), total / 20);
  if (HasFailure()) WriteRgb("scene_textured", out.rgb);
}

TEST(SceneRenderTest, SameSeedSameBytesOtherSeedOtherTextures) {
  const Scene& scene = DefaultScene();
  const RenderOutput first = RenderWithSeed(scene, kSeed, scene.light);
  const RenderOutput again = RenderWithSeed(scene, kSeed, scene.light);
  const RenderOutput other = RenderWithSeed(scene, kSeed + 1, scene.light);
  EXPECT_TRUE(SameBytes(first.rgb, again.rgb));
  EXPECT_TRUE(SameBytes(first.depth, again.depth));
  EXPECT_TRUE(SameBytes(first.mask, again.mask));
  // Same geometry: depth and mask are untouched by the texture seed ...
  EXPECT_TRUE(SameBytes(first.depth, other.depth));
  EXPECT_TRUE(SameBytes(first.mask, other.mask));
  // ... but most item pixels change colour.
  const cv::Mat items = first.mask >= kFirstItemId;
  cv::Mat diff;
  cv::absdiff(first.rgb, other.rgb, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  const int changed = cv::countNonZero((diff > 3) & items);
  EXPECT_GT(changed, cv::countNonZero(items) / 2) << changed << " of " << cv::countNonZero(items);
  if (HasFailure()) {
    WriteRgb("scene_seed_first", first.rgb);
    WriteRgb("scene_seed_other", other.rgb);
  }
}

TEST(SceneRenderTest, ItemTexturesHaveContrast) {
  // Ambient light only: flat shading paints each item in exactly one colour
  // (grey std-dev 0 inside its mask), so all contrast measured is texture.
  const Scene& scene = DefaultScene();
  Light ambient_only = scene.light;
  ambient_only.ambient = 0.9;
  ambient_only.intensity = 0.0;
  std::vector<TriangleMesh> storage;
  std::vector<RenderMesh> meshes = SceneRenderMeshes(scene, &storage);
  Renderer renderer(scene.intrinsics.width, scene.intrinsics.height);
  const RenderOutput textured = renderer.Render(meshes, scene.intrinsics, scene.X_BC, ambient_only);
  for (RenderMesh& m : meshes) m.look = SurfaceLook::kFlat;
  const RenderOutput flat = renderer.Render(meshes, scene.intrinsics, scene.X_BC, ambient_only);
  // Interior pixels only (eroded masks), items with at least 2,000 of them.
  constexpr int kMinPixels = 2000;
  constexpr double kMinTexturedStd = 8.0;  // grey levels; flat gives < 1
  cv::Mat grey_textured, grey_flat;
  cv::cvtColor(textured.rgb, grey_textured, cv::COLOR_BGR2GRAY);
  cv::cvtColor(flat.rgb, grey_flat, cv::COLOR_BGR2GRAY);
  int measured = 0, contrasted = 0;
  for (size_t i = 0; i < scene.items.size(); ++i) {
    cv::Mat inside = textured.mask == static_cast<int>(kFirstItemId + i);
    cv::erode(inside, inside, cv::Mat::ones(5, 5, CV_8UC1));
    if (cv::countNonZero(inside) < kMinPixels) continue;
    cv::Scalar mean, std_textured, std_flat;
    cv::meanStdDev(grey_textured, mean, std_textured, inside);
    cv::meanStdDev(grey_flat, mean, std_flat, inside);
    EXPECT_LT(std_flat[0], 1.0) << "item " << i;
    ++measured;
    if (std_textured[0] > kMinTexturedStd) ++contrasted;
    std::cerr << "item " << i << " (" << scene.items[i].family << "): grey std-dev "
              << std_textured[0] << " textured, " << std_flat[0] << " flat\n";
  }
  ASSERT_GE(measured, 2);
  // Most items carry prints; a plain cardboard side may be calmer.
  EXPECT_GE(contrasted * 2, measured) << contrasted << " of " << measured;
  if (HasFailure()) WriteRgb("scene_contrast", textured.rgb);
}

}  // namespace
}  // namespace stowsim::sim
