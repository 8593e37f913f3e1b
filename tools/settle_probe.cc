// Settles scenes of a family and prints per-scene statistics (development aid).
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "sim/scene_generator.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: settle_probe CONFIG [COUNT] [FIRST_SEED]\n");
    return 2;
  }
  const auto config = stowsim::sim::LoadSceneConfig(argv[1]);
  const int count = argc > 2 ? std::atoi(argv[2]) : 5;
  const int first = argc > 3 ? std::atoi(argv[3]) : 0;
  for (int s = first; s < first + count; ++s) {
    const auto t0 = std::chrono::steady_clock::now();
    try {
      const auto scene = stowsim::sim::GenerateScene(config, s);
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      double dev = 0;
      for (double d : scene.wall_deviation) dev = std::max(dev, d);
      std::printf(
          "seed %d: %zu items gcu %.3f attempts %d steps %d pen %.2fmm wall %.1fmm %.0f ms  rej:",
          s, scene.items.size(), scene.gcu, scene.attempts, scene.settle_steps,
          scene.max_penetration * 1e3, dev * 1e3, ms);
      for (const auto& [r, n] : scene.rejections.by_reason) std::printf(" [%s]=%d", r.c_str(), n);
      std::printf("\n");
    } catch (const std::exception& e) {
      std::printf("seed %d: FAILED %s\n", s, e.what());
    }
  }
}
