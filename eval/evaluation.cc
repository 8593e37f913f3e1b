#include "eval/evaluation.h"

namespace stowsim::eval {

const char* CostAgainstName(CostAgainst g) {
  return g == CostAgainst::kReconstructed ? "reconstructed" : "true";
}

validator::MetricsTable TabulateSplit(const Evaluation& evaluation, int method, int split,
                                      CostAgainst against) {
  const std::vector<validator::SceneMetrics>& all =
      evaluation.methods.at(method).scenes[static_cast<int>(against)];
  std::vector<validator::SceneMetrics> scenes;
  for (int i : evaluation.splits.at(split).scenes) scenes.push_back(all.at(i));
  return validator::Tabulate(scenes);
}

}  // namespace stowsim::eval
