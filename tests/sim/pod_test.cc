// The pod description read from its URDF (sim/pod.h): the interior is the box
// the wall links' inner faces enclose, and a URDF without a pod's links is
// refused naming the file and the link.

#include "sim/pod.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "tests/testing/input_error.h"

namespace stowsim::sim {
namespace {

namespace fs = std::filesystem;
using testing::InputErrorOf;

const std::string kPodUrdf = std::string(STOWSIM_SOURCE_ROOT) + "/assets/pod.urdf";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The shipped URDF with each `from` replaced by its `to` (once), written to a temporary.
std::string Variant(const std::string& name,
                    const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = ReadFile(kPodUrdf);
  for (const auto& [from, to] : edits) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  const std::string path = (fs::temp_directory_path() / ("stowsim_pod_" + name + ".urdf")).string();
  std::ofstream(path) << text;
  return path;
}

TEST(PodTest, TheShippedUrdfDescribesTheNominalPod) {
  const PodDescription d = LoadPodDescription(kPodUrdf);
  // The URDF's boxes: left and right walls 4 mm thick centred at y = ±0.132,
  // bottom and top 4 mm thick centred at z = -0.002 and 0.252.
  EXPECT_NEAR(d.nominal_width, 0.26, 1e-12);
  EXPECT_NEAR(d.nominal_height, 0.25, 1e-12);
  EXPECT_NEAR(d.nominal_depth, 0.28, 1e-12);
  EXPECT_NEAR(d.wall_thickness, 0.004, 1e-12);
  EXPECT_GT(d.lip_height, 0);
  EXPECT_LT(d.lip_height, d.nominal_height);
}

TEST(PodTest, MovingAWallLinkMovesTheInterior) {
  // The left wall 1 cm further out (its visual and its collision box): the
  // interior is 1 cm wider.
  const std::string from = "<origin xyz=\"0.14 0.132 0.125\"",
                    to = "<origin xyz=\"0.14 0.142 0.125\"";
  const std::string path = Variant("wider", {{from, to}, {from, to}});
  EXPECT_NEAR(LoadPodDescription(path).nominal_width, 0.27, 1e-12);
  fs::remove(path);
}

TEST(PodTest, RefusesAUrdfWithoutAPodLinkNamingIt) {
  // A valid URDF whose lip link (and its joint's child) has another name.
  const std::string path = Variant("nolip", {{"<link name=\"lip\">", "<link name=\"band\">"},
                                             {"<child link=\"lip\"/>", "<child link=\"band\"/>"}});
  EXPECT_EQ(InputErrorOf([&] { LoadPodDescription(path); }),
            path + ": link lip = (missing), the pod needs this link");
  fs::remove(path);
  EXPECT_EQ(InputErrorOf([] { LoadPodDescription("/nonexistent/pod.urdf"); }),
            "/nonexistent/pod.urdf: file = (unreadable), must be a readable URDF file");
}

}  // namespace
}  // namespace stowsim::sim
