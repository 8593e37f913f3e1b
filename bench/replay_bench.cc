// Physics replay cost: milliseconds per replay of a production trajectory on
// one core, by strategy, over default-family scenes (settled once, outside the
// timing). Each replay is timed `--repeats` times; min and median over all
// (scene, repeat) pairs are reported, as thread CPU time, one JSON object per result (DESIGN.md
// §8).
// Then item creep with the blade outside the pod (an Approach 15 cm in front
// of the opening only): the largest item displacement per replay, p50/p90/max
// over `--creep-scenes` scenes, and the median presettle time (items at rest).
//   build/bench/replay_bench [--family scenes/default.yaml] [--scenes 12] [--repeats 3]
//                            [--creep-scenes 24]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <map>
#include <string>
#include <vector>

#include "core/rng.h"
#include "generator/episode_builder.h"
#include "generator/production_policy.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"
#include "validator/replay.h"
#include "validator/scene_geometry.h"

using namespace stowsim;

int main(int argc, char** argv) {
  std::string family = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/default.yaml";
  int scenes = 12, repeats = 3, creep_scenes = 24;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--family")) family = argv[i + 1];
    if (!std::strcmp(argv[i], "--scenes")) scenes = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--repeats")) repeats = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--creep-scenes")) creep_scenes = std::atoi(argv[i + 1]);
  }
  const sim::SceneConfig config = sim::LoadSceneConfig(family);
  const BladeSpec blade = LoadBladeSpec(std::string(STOWSIM_SOURCE_ROOT) + "/assets/blade.urdf");
  const validator::ReplayConfig replay_config =
      validator::LoadReplayConfig(std::string(STOWSIM_SOURCE_ROOT) + "/config/replay.yaml");
  std::map<std::string, std::vector<double>> ms;  // by strategy
  std::map<std::string, std::vector<double>> steps;
  for (int k = 0; k < scenes; ++k) {
    const uint64_t seed = generator::EpisodeSeed(7, k);
    const sim::Scene scene = sim::GenerateScene(config, seed);
    const validator::CostField field(validator::CostGeometryFromScene(scene));
    Rng rng(Rng::DeriveSeed(seed, 0x706f6c696379ULL));
    const generator::ProductionLabel label =
        generator::RunProductionPolicy(scene, field, blade, rng);
    const std::vector<validator::TrajectoryStep>& t = label.trajectory;
    const std::string name = Name(label.strategy);
    for (int r = 0; r < repeats; ++r) {
      // Thread CPU time: robust to other processes sharing the core.
      timespec t0{}, t1{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);
      const validator::ReplayResult result =
          validator::Replay(scene, blade, t, replay_config, "bench");
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
      ms[name].push_back(1e3 * (t1.tv_sec - t0.tv_sec) + 1e-6 * (t1.tv_nsec - t0.tv_nsec));
      steps[name].push_back(result.steps);
    }
  }
  for (auto& [name, v] : ms) {
    std::sort(v.begin(), v.end());
    std::vector<double>& s = steps[name];
    std::sort(s.begin(), s.end());
    for (const auto& [agg, value] : {std::pair{"min", v.front()}, {"median", v[v.size() / 2]}}) {
      std::printf(
          "{\"name\": \"replay_ms_%s_%s\", \"value\": %.2f, \"unit\": \"ms (thread CPU)\", "
          "\"conditions\": {\"family\": \"%s\", \"strategy\": \"%s\", \"replays\": %zu, "
          "\"threads\": 1, "
          "\"median_steps\": %.0f, \"timestep_s\": %.6f}}\n",
          name.c_str(), agg, value, family.c_str(), name.c_str(), v.size(), s[s.size() / 2],
          replay_config.timestep);
    }
  }
  // Creep: the blade never enters.
  std::vector<double> creep_mm, presettle_s;
  for (int k = 0; k < creep_scenes; ++k) {
    const sim::Scene scene = sim::GenerateScene(config, generator::EpisodeSeed(11, k));
    const std::vector<validator::TrajectoryStep> outside = {
        {validator::Primitive::kApproach,
         StraightPlacement(-0.15, 0.0, scene.pod.height / 2, 0.0, 0.0)}};
    const validator::ReplayResult r =
        validator::Replay(scene, blade, outside, replay_config, "creep");
    creep_mm.push_back(1000 * r.max_item_displacement);
    presettle_s.push_back(r.presettle_time);
  }
  if (!creep_mm.empty()) {
    std::sort(creep_mm.begin(), creep_mm.end());
    std::sort(presettle_s.begin(), presettle_s.end());
    const auto at = [&](double q) {
      return creep_mm[std::min(creep_mm.size() - 1, static_cast<size_t>(q * creep_mm.size()))];
    };
    for (const auto& [agg, value] :
         {std::pair{"p50", at(0.5)}, {"p90", at(0.9)}, {"max", creep_mm.back()}}) {
      std::printf(
          "{\"name\": \"replay_creep_mm_%s\", \"value\": %.3f, \"unit\": \"mm\", "
          "\"conditions\": {\"family\": \"%s\", \"scenes\": %zu, \"blade\": \"outside\", "
          "\"median_presettle_s\": %.3f}}\n",
          agg, value, family.c_str(), creep_mm.size(), presettle_s[presettle_s.size() / 2]);
    }
  }
  return 0;
}
