// Checks of a generated scene as written to disk: the rendered (noise-free)
// depth and mask against rays cast into the exported meshes, the JSON round
// trip, the 16-bit depth encoding, and clear errors on malformed scene files.
#include "io/scene_io.h"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"
#include "io/mesh/mesh_io.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"
#include "tests/sim/testing/ray_cast.h"

namespace stowsim::io {
namespace {

using sim::GenerateScene;
using sim::LoadSceneConfig;
using sim::Renderer;
using sim::RenderMesh;
using sim::RenderOutput;
using sim::RenderScene;
using sim::Scene;
using sim::SceneConfig;
using sim::SceneRenderMeshes;
using ::testing::HasSubstr;

std::string Family(const std::string& name) {
  return std::string(STOWSIM_SOURCE_ROOT) + "/scenes/" + name + ".yaml";
}

class WrittenSceneTest : public ::testing::TestWithParam<std::string> {};

TEST_P(WrittenSceneTest, RenderedViewMatchesRaysCastIntoExportedMeshes) {
  const SceneConfig config = LoadSceneConfig(Family(GetParam()));
  const Scene scene = GenerateScene(config, 3);
  Renderer renderer(scene.intrinsics.width, scene.intrinsics.height);
  const RenderOutput view = RenderScene(scene, &renderer, config.depth_noise, /*noisy=*/false);
  const std::string dir = ::testing::TempDir() + "/scene_io_" + GetParam();
  WriteSceneDirectory(scene, view, dir);

  // Depth: rays into scene.ply (one merged mesh, as any viewer would load it).
  const TriangleMesh ply = LoadMesh(dir + "/scene.ply");
  const TriangleMesh* ply_ptr = &ply;
  const sim::testing::Reference from_ply = sim::testing::RayCast(
      {RenderMesh{ply_ptr, Eigen::Vector3f::Ones(), 1}}, scene.intrinsics, scene.X_BC, 3.0);
  // Ids: rays into the elements rebuilt from scene.json.
  const Scene reloaded = LoadSceneJson(dir + "/scene.json");
  std::vector<TriangleMesh> storage;
  const sim::testing::Reference from_json = sim::testing::RayCast(
      SceneRenderMeshes(reloaded, &storage), reloaded.intrinsics, reloaded.X_BC, 3.0);

  const cv::Mat depth =
      DepthFromMillimetreTenths(cv::imread(dir + "/depth.png", cv::IMREAD_UNCHANGED));
  const cv::Mat mask = cv::imread(dir + "/mask.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.size(), view.depth.size());
  ASSERT_EQ(mask.type(), CV_8UC1);
  int depth_agree = 0, mask_agree = 0, hits = 0;
  const int pixels = depth.rows * depth.cols;
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const float ref = from_ply.depth.at<float>(v, u);
      const float got = depth.at<float>(v, u);
      hits += ref > 0;
      // 1 mm tolerance; the PNG's 0.1 mm quantisation uses 0.05 mm of it.
      depth_agree += (ref == 0 && got == 0) || (ref > 0 && got > 0 && std::abs(ref - got) <= 1e-3f);
      mask_agree += mask.at<uint8_t>(v, u) == from_json.mask.at<uint8_t>(v, u);
    }
  }
  EXPECT_GT(hits, pixels / 4) << "the pod should fill a good part of the view";
  EXPECT_GE(depth_agree, 0.99 * pixels)
      << "depth within 1 mm on " << depth_agree << " of " << pixels;
  EXPECT_GE(mask_agree, 0.99 * pixels) << "mask ids agree on " << mask_agree << " of " << pixels;
  // Every item that the ray caster sees appears in the mask too.
  for (size_t i = 0; i < scene.items.size(); ++i) {
    const int id = kFirstItemId + static_cast<int>(i);
    if (cv::countNonZero(from_json.mask == id) > 50) {
      EXPECT_GT(cv::countNonZero(mask == id), 0) << "item " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Families, WrittenSceneTest,
                         ::testing::Values("default", "high_clutter", "deformed"));

TEST(SceneIoTest, JsonRoundTripKeepsEveryField) {
  const Scene scene = GenerateScene(LoadSceneConfig(Family("default")), 11);
  const nlohmann::json once = SceneToJson(scene);
  const nlohmann::json patch = nlohmann::json::diff(once, SceneToJson(SceneFromJson(once, "mem")));
  // Only quaternion components may differ, by rounding in the quaternion ->
  // matrix -> quaternion trip; every other field comes back exactly.
  for (const auto& op : patch) {
    const std::string path = op["path"].get<std::string>();
    ASSERT_EQ(op["op"], "replace") << op.dump();
    ASSERT_TRUE(path.find("/pose/") != std::string::npos ||
                path.find("/X_BC/") != std::string::npos)
        << path;
    EXPECT_NEAR(op["value"].get<double>(), once[nlohmann::json::json_pointer(path)].get<double>(),
                1e-14)
        << path;
  }
}

TEST(SceneIoTest, DepthEncodingIsTenthsOfAMillimetre) {
  cv::Mat depth(1, 4, CV_32F);
  depth.at<float>(0, 0) = 0.5f;
  depth.at<float>(0, 1) = 0.0f;
  depth.at<float>(0, 2) = 7.0f;  // beyond 6.5535 m: no return
  depth.at<float>(0, 3) = 0.12345f;
  const cv::Mat encoded = DepthToMillimetreTenths(depth);
  EXPECT_EQ(encoded.at<uint16_t>(0, 0), 5000);
  EXPECT_EQ(encoded.at<uint16_t>(0, 1), 0);
  EXPECT_EQ(encoded.at<uint16_t>(0, 2), 0);
  EXPECT_EQ(encoded.at<uint16_t>(0, 3), 1235);  // rounded, not truncated (1234.5 -> 1235)
}

TEST(SceneIoTest, MalformedSceneJsonNamesFileAndField) {
  const std::string path = ::testing::TempDir() + "/bad_scene.json";
  nlohmann::json j = SceneToJson(GenerateScene(LoadSceneConfig(Family("sparse")), 2));
  j["items"][0]["scale"] = {0.1, -0.2, 0.1};
  std::ofstream(path) << j.dump();
  try {
    LoadSceneJson(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path + ": items[0].scale = [0.1,-0.2,0.1], must be positive"));
  }
  std::ofstream(path) << "{ not json";
  EXPECT_THROW(LoadSceneJson(path), InputError);
}

}  // namespace
}  // namespace stowsim::io
