// Stress (label "slow", skipped by CI): 500 high-clutter episodes complete with
// no crash and no item outside its pod; the rejection rate is reported.
#include <filesystem>

#include <gtest/gtest.h>

#include "generator/generate.h"
#include "io/dataset.h"

namespace stowsim::generator {
namespace {

TEST(StressTest, FiveHundredHighClutterEpisodes) {
  const std::string dir = ::testing::TempDir() + "/stress_high_clutter";
  std::filesystem::remove_all(dir);
  GenerateOptions o;
  o.config_path = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/high_clutter.yaml";
  o.episodes = 500;
  o.out_dir = dir;
  o.threads = 2;
  o.progress = false;
  const DatasetSummary summary = RunGenerate(o);
  ASSERT_EQ(summary.episodes, 500);
  int escaped = 0;
  for (const std::string& shard : io::ListShards(dir)) {
    for (const io::Episode& ep : io::ReadShard(shard)) {
      const PodGeometry& pod = ep.scene.pod;
      for (const sim::SceneItem& item : ep.scene.items) {
        const Eigen::AlignedBox3d box = item.MeshInB().Bounds();
        const bool inside = box.min().x() >= -0.02 && box.min().z() >= -0.002 &&
                            box.max().x() <= pod.depth + 0.06 &&
                            std::abs(box.center().y()) <= pod.width / 2 &&
                            box.max().z() <= pod.height + 0.06;
        escaped += inside ? 0 : 1;
      }
    }
  }
  EXPECT_EQ(escaped, 0);
  const double rate =
      static_cast<double>(summary.rejections) / (summary.rejections + summary.episodes);
  ::testing::Test::RecordProperty("rejection_rate", std::to_string(rate));
  std::printf("high_clutter x500: rejection rate %.3f (%d rejected attempts), %.2f episodes/s\n%s",
              rate, summary.rejections, summary.generated / summary.seconds,
              FormatSummary(summary).c_str());
}

}  // namespace
}  // namespace stowsim::generator
