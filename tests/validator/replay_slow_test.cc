// Slow (label "slow"): static cost vs physics replay over 200 default-family
// scenes. For each scene the lowest-cost straight Direct placement on a 1 cm
// lateral scan is replayed. Invariants: no replay throws, replays of valid
// placements mostly succeed, and the two validators mostly agree.
// STOWSIM_REPLAY_SLOW_SCENES overrides the scene count.
#include <algorithm>
#include <cstdlib>

#include <gtest/gtest.h>

#include "sim/scene_config.h"
#include "sim/scene_generator.h"
#include "validator/agreement.h"
#include "validator/replay.h"
#include "validator/scene_geometry.h"

namespace stowsim::validator {
namespace {

TEST(ReplaySlowTest, StaticAndReplayAgreeOnMostDefaultScenes) {
  const char* env = std::getenv("STOWSIM_REPLAY_SLOW_SCENES");
  const int scenes = env ? std::atoi(env) : 200;
  const std::string root = STOWSIM_SOURCE_ROOT;
  const sim::SceneConfig config = sim::LoadSceneConfig(root + "/scenes/default.yaml");
  const BladeSpec blade = LoadBladeSpec(root + "/assets/blade.urdf");
  const ReplayConfig replay = LoadReplayConfig(root + "/config/replay.yaml");
  std::vector<AgreementRow> rows;
  for (int k = 0; k < scenes; ++k) {
    const sim::Scene scene = sim::GenerateScene(config, 1000 + k);
    const CostField field(CostGeometryFromScene(scene));
    const double z = scene.pod.lip_height + blade.height / 2 + 0.01;
    const double extension = std::clamp(field.mean_item_x() + 0.05, 0.05, blade.max_extension);
    BladePlacement best;
    double best_cost = 1e9;
    for (double y = -scene.pod.width / 2 + 0.02; y <= scene.pod.width / 2 - 0.02; y += 0.01) {
      const BladePlacement p = StraightPlacement(-0.02, y, z, 0, extension);
      const double c = EvaluateCost(field, blade, p, Strategy::kDirect).total;
      if (c < best_cost) best_cost = c, best = p;
    }
    const std::string context = "scene " + std::to_string(k);
    const ReplayResult r = Replay(
        scene, blade, ExpandTrajectory(Strategy::kDirect, best, field, scene.pod, blade, context),
        replay, context);
    rows.push_back({static_cast<uint64_t>(k), Strategy::kDirect, best_cost, r.verdict, r.detail});
  }
  const AgreementReport report = ComputeAgreement(rows);
  std::printf("%s", FormatAgreement(report).c_str());
  const int valid = report.counts[1][0] + report.counts[1][1];
  ASSERT_GT(valid, scenes / 2);
  EXPECT_GE(report.counts[1][1], 0.8 * valid);
  EXPECT_GE(report.agreement, 0.7);
}

}  // namespace
}  // namespace stowsim::validator
