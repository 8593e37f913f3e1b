// Calibration aid for the production policy: runs it on N scenes of a family
// and prints the strategy mix and the executed poses' cost.
//   policy_probe CONFIG N [direct_threshold_cm corner_threshold_cm noise_scale]
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "generator/production_policy.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"
#include "validator/scene_geometry.h"

int main(int argc, char** argv) {
  using namespace stowsim;
  if (argc < 3) {
    std::fprintf(stderr, "usage: policy_probe CONFIG N [direct_gap corner noise_scale]\n");
    return 2;
  }
  const sim::SceneConfig config = sim::LoadSceneConfig(argv[1]);
  const int n = std::atoi(argv[2]);
  generator::PolicyOptions o;
  if (argc > 3) o.direct_gap = std::atof(argv[3]);
  if (argc > 4) o.corner_threshold_cm = std::atof(argv[4]);
  if (argc > 5) {
    const double k = std::atof(argv[5]);
    o.noise_lateral *= k;
    o.noise_height *= k;
    o.noise_roll_deg *= k;
    o.noise_extension *= k;
  }
  const BladeSpec blade = LoadBladeSpec(sim::StowsimRoot() + "/assets/blade.urdf");
  std::map<int, int> mix;
  std::map<int, double> cost_by;
  double cost = 0;
  int valid = 0;
  for (int seed = 0; seed < n; ++seed) {
    const sim::Scene scene = sim::GenerateScene(config, seed);
    const validator::CostField field(validator::CostGeometryFromScene(scene));
    Rng rng(seed);
    const auto label = generator::RunProductionPolicy(scene, field, blade, rng, o);
    ++mix[static_cast<int>(label.strategy)];
    cost_by[static_cast<int>(label.strategy)] += label.cost;
    cost += label.cost;
    valid += label.cost < 1.0;
  }
  std::printf(
      "n %d: Direct %d Corner %d Wall %d | mean cost %.3f (D %.2f C %.2f W %.2f) valid %.2f\n", n,
      mix[0], mix[1], mix[2], cost / n, mix[0] ? cost_by[0] / mix[0] : 0,
      mix[1] ? cost_by[1] / mix[1] : 0, mix[2] ? cost_by[2] / mix[2] : 0, double(valid) / n);
}
