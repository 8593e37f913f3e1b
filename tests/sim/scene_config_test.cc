// Scene-family configs: every shipped family loads, and each kind of bad field
// is refused with "<file>: <field> = <value>, <rule>" before any work starts.
#include "sim/scene_config.h"

#include <fstream>
#include <regex>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/errors.h"

namespace stowsim::sim {
namespace {

using ::testing::HasSubstr;

const std::string kRoot = STOWSIM_SOURCE_ROOT;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The default family's text with one line replaced.
std::string DefaultWith(const std::string& from, const std::string& to) {
  std::string text = ReadFile(kRoot + "/scenes/default.yaml");
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseSceneConfig(text, "scenes/x.yaml", kRoot + "/scenes");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SceneConfigTest, EveryShippedFamilyLoads) {
  for (const char* family : {"default", "sparse", "high_clutter", "deformed", "test_shift"}) {
    const SceneConfig config = LoadSceneConfig(kRoot + "/scenes/" + family + ".yaml");
    EXPECT_EQ(config.name, family);
    EXPECT_FALSE(config.families.empty());
    EXPECT_EQ(config.intrinsics.width, 640);
    EXPECT_EQ(config.intrinsics.height, 480);
  }
}

TEST(SceneConfigTest, NegativeCountNamesFileFieldValueAndRule) {
  EXPECT_EQ(ErrorOf(DefaultWith("count: [7, 15]", "count: [-3, 15]")),
            "scenes/x.yaml: items.count = -3, must be >= 1");
}

TEST(SceneConfigTest, ReversedRangeIsRefused) {
  EXPECT_EQ(ErrorOf(DefaultWith("width: [0.24, 0.28]", "width: [0.28, 0.24]")),
            "scenes/x.yaml: pod.width = [0.28, 0.24], min must be <= max");
}

TEST(SceneConfigTest, PodLargerThanVoxelGridIsRefused) {
  EXPECT_EQ(ErrorOf(DefaultWith("depth: [0.26, 0.29]", "depth: [0.26, 0.35]")),
            "scenes/x.yaml: pod.depth = [0.26, 0.35], must lie within [0.1, 0.3]");
}

TEST(SceneConfigTest, UnknownFieldIsRefusedWithTheKnownOnes) {
  EXPECT_THAT(ErrorOf(DefaultWith("  stiffness: 250", "  stifness: 250")),
              HasSubstr("scenes/x.yaml: walls.stifness = 250, unknown field (known: "));
}

TEST(SceneConfigTest, MissingMeshNamesTheFamilyIndex) {
  EXPECT_THAT(
      ErrorOf(DefaultWith("mesh: assets/items/rock.obj", "mesh: assets/items/nope.obj")),
      HasSubstr(
          "scenes/x.yaml: items.families[8].mesh = assets/items/nope.obj, file does not exist"));
}

TEST(SceneConfigTest, NonNumberIsRefused) {
  EXPECT_EQ(ErrorOf(DefaultWith("fx: 525", "fx: wide")),
            "scenes/x.yaml: camera.fx = wide, must be a number");
}

TEST(SceneConfigTest, BadOrientationIsRefused) {
  EXPECT_EQ(
      ErrorOf(DefaultWith("orientation: any}", "orientation: sideways}")),
      "scenes/x.yaml: items.families[2].orientation = sideways, must be one of upright, lying, "
      "any");
}

TEST(SceneConfigTest, BadDepthNoiseFieldIsRefused) {
  EXPECT_THAT(ErrorOf(DefaultWith("  enabled: true", "  enabled: true\n  edge_dropout: 1.5")),
              HasSubstr("scenes/x.yaml: depth_noise.edge_dropout = 1.5"));
}

TEST(SceneConfigTest, AFamilyRangeNamesTheFamilyIndex) {
  EXPECT_EQ(ErrorOf(DefaultWith("z: [0.02, 0.04]}", "z: [0, 0.04]}")),
            "scenes/x.yaml: items.families[1].size.z = 0.000000, min must be > 0");
}

TEST(SceneConfigTest, ParsingErrorsComeBeforeRangeErrors) {
  // The file is parsed whole (types, names, unknown keys) before its values
  // are checked, so a later non-number is reported before an earlier range.
  const std::string text = DefaultWith("fx: 525", "fx: wide");
  const auto at = text.find("nodes: 7");
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(ErrorOf(std::string(text).replace(at, 8, "nodes: 100")),
            "scenes/x.yaml: camera.fx = wide, must be a number");
}

TEST(SceneConfigTest, CheckHoldsAConfigBuiltInCodeToTheFileRules) {
  SceneConfig config = LoadSceneConfig(kRoot + "/scenes/default.yaml");
  EXPECT_TRUE(CheckSceneConfig(config).ok()) << CheckSceneConfig(config).Message();
  config.wall_nodes = 100;
  config.depth_noise.sigma_base = -1;
  const OptionChecks checks = CheckSceneConfig(config);
  ASSERT_EQ(checks.violations().size(), 2u);
  EXPECT_EQ(checks.violations()[0].Message(), "walls.nodes = 100, must be in [4, 64]");
  EXPECT_EQ(checks.violations()[1].Message(), "depth_noise.sigma_base = -1, must be >= 0");
}

TEST(SceneConfigTest, UnreadableAndInvalidFilesAreRefused) {
  try {
    LoadSceneConfig("/nonexistent/family.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "/nonexistent/family.yaml: file = unreadable, must exist and be readable");
  }
  EXPECT_THAT(ErrorOf("name: [unclosed"), HasSubstr("scenes/x.yaml: line 1 = invalid YAML"));
}

}  // namespace
}  // namespace stowsim::sim
