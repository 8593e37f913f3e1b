// Calibration aid for the scene families and the production policy: generates
// N scenes of a family, runs the policy on each and prints what the scenes hold
// (items per scene, families per scene, GCU, standing / leaning / lying items,
// rejected attempts by reason) and the strategy mix and cost of the executed poses.
//   policy_probe CONFIG N [field=value ...]
// where field is a PolicyOptions field (direct_threshold_cm, direct_gap,
// corner_threshold_cm, wall_threshold_cm, ...) overriding the family's policy.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/share_dir.h"
#include "generator/production_policy.h"
#include "sim/item_pose.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"
#include "validator/scene_geometry.h"

namespace {

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[static_cast<size_t>(q * (v.size() - 1) + 0.5)];
}

}  // namespace

int main(int argc, char** argv) {
  using namespace stowsim;
  if (argc < 3) {
    std::fprintf(stderr, "usage: policy_probe CONFIG N [field=value ...]\n");
    return 2;
  }
  const sim::SceneConfig config = sim::LoadSceneConfig(argv[1]);
  const int n = std::atoi(argv[2]);
  std::map<std::string, double> overrides = config.policy;
  for (int a = 3; a < argc; ++a) {
    const std::string arg = argv[a];
    const size_t eq = arg.find('=');
    if (eq == std::string::npos) {
      std::fprintf(stderr, "policy_probe: %s: expected field=value\n", argv[a]);
      return 2;
    }
    overrides[arg.substr(0, eq)] = std::atof(arg.c_str() + eq + 1);
  }
  const generator::PolicyOptions o =
      generator::PolicyOptionsFor(overrides, "policy_probe " + config.file);
  const BladeSpec blade = LoadBladeSpec(BladeUrdfPath());
  std::map<int, int> mix, valid_by;
  std::map<int, double> cost_by;
  std::map<std::string, int> rejections;
  std::vector<double> counts, family_counts, gcus;
  int standing = 0, leaning = 0, lying = 0, at_least_18 = 0;
  double settle_steps = 0, scene_seconds = 0;
  double cost = 0;
  int valid = 0;
  for (int seed = 0; seed < n; ++seed) {
    const auto start = std::chrono::steady_clock::now();
    const sim::Scene scene = sim::GenerateScene(config, seed);
    scene_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    settle_steps += scene.settle_steps;
    for (const auto& [reason, k] : scene.rejections.by_reason) rejections[reason] += k;
    counts.push_back(static_cast<double>(scene.items.size()));
    at_least_18 += scene.items.size() >= 18;
    gcus.push_back(scene.gcu);
    std::set<std::string> families;
    for (const sim::SceneItem& item : scene.items) {
      families.insert(item.family);
      const sim::ItemPose pose = sim::PoseOf(item);
      (pose == sim::ItemPose::kStanding  ? standing
       : pose == sim::ItemPose::kLeaning ? leaning
                                         : lying) += 1;
    }
    family_counts.push_back(static_cast<double>(families.size()));
    const validator::CostField field(validator::CostGeometryFromScene(scene));
    Rng rng(seed);
    const auto label = generator::RunProductionPolicy(scene, field, blade, rng, o);
    const int s = static_cast<int>(label.strategy);
    ++mix[s];
    cost_by[s] += label.cost;
    valid_by[s] += label.cost < 1.0;
    cost += label.cost;
    valid += label.cost < 1.0;
  }
  double mean_families = 0;
  for (double f : family_counts) mean_families += f / n;
  const int items = standing + leaning + lying;
  std::printf(
      "scenes %d: items p25 %.0f median %.0f p75 %.0f max %.0f, >= 18 items %.0f %%, families "
      "%.1f, GCU min %.2f median %.2f | standing %.0f %% leaning %.0f %% lying %.0f %%\n",
      n, Quantile(counts, 0.25), Quantile(counts, 0.5), Quantile(counts, 0.75),
      Quantile(counts, 1.0), 100.0 * at_least_18 / n, mean_families, Quantile(gcus, 0.0),
      Quantile(gcus, 0.5), 100.0 * standing / items, 100.0 * leaning / items,
      100.0 * lying / items);
  std::printf("scene: %.0f ms and %.0f settle steps per scene\n", 1e3 * scene_seconds / n,
              settle_steps / n);
  std::printf("rejected attempts:");
  for (const auto& [reason, k] : rejections) std::printf(" %s %d;", reason.c_str(), k);
  std::printf("\n");
  const auto mean = [&](int s) { return mix[s] ? cost_by[s] / mix[s] : 0.0; };
  std::printf(
      "policy: Direct %d Corner %d Wall %d | mean cost %.3f (D %.2f C %.2f W %.2f) valid %.2f "
      "(D %d C %d W %d)\n",
      mix[0], mix[1], mix[2], cost / n, mean(0), mean(1), mean(2), double(valid) / n, valid_by[0],
      valid_by[1], valid_by[2]);
}
