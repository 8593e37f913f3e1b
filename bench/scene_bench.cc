// Scene-layer benchmarks (Google Benchmark): settling a default scene, rendering
// one 640x480 view (without and with depth noise, and the noise model alone),
// plus items per scene and the rejection rate. Prints one JSON object per result: {"name", "value",
// "unit", "conditions"}, using the minimum and the median over repetitions (timings on shared
// machines are noisy).
//
//   build/bench/scene_bench [--family scenes/default.yaml] [--scenes 20]
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/bench_util.h"

#include "sim/depth_noise.h"
#include "sim/renderer.h"
#include "sim/scene.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"

namespace {

namespace sim = stowsim::sim;

std::string g_family = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/default.yaml";
int g_scenes = 20;

struct Totals {
  int scenes = 0, attempts = 0, items = 0;
};
Totals g_totals;

void BM_GenerateScene(benchmark::State& state) {
  static const sim::SceneConfig config = sim::LoadSceneConfig(g_family);
  static uint64_t seed = 0;  // each repetition settles the next seed
  for (auto _ : state) {
    const sim::Scene scene = sim::GenerateScene(config, seed++);
    g_totals.scenes += 1;
    g_totals.attempts += scene.attempts;
    g_totals.items += static_cast<int>(scene.items.size());
    benchmark::DoNotOptimize(scene.gcu);
  }
}

void BM_RenderView(benchmark::State& state) {
  const sim::SceneConfig config = sim::LoadSceneConfig(g_family);
  const sim::Scene scene = sim::GenerateScene(config, 7);
  sim::Renderer renderer(scene.intrinsics.width, scene.intrinsics.height);
  for (auto _ : state) {
    const sim::RenderOutput view = sim::RenderScene(scene, &renderer, config.depth_noise, false);
    benchmark::DoNotOptimize(view.depth.data);
  }
}

void BM_RenderViewWithNoise(benchmark::State& state) {
  const sim::SceneConfig config = sim::LoadSceneConfig(g_family);
  const sim::Scene scene = sim::GenerateScene(config, 7);
  sim::Renderer renderer(scene.intrinsics.width, scene.intrinsics.height);
  for (auto _ : state) {
    const sim::RenderOutput view = sim::RenderScene(scene, &renderer, config.depth_noise, true);
    benchmark::DoNotOptimize(view.depth.data);
  }
}

// The depth-noise model alone, on the clean depth of the same view.
void BM_DepthNoise(benchmark::State& state) {
  const sim::SceneConfig config = sim::LoadSceneConfig(g_family);
  const sim::Scene scene = sim::GenerateScene(config, 7);
  sim::Renderer renderer(scene.intrinsics.width, scene.intrinsics.height);
  const cv::Mat clean = sim::RenderScene(scene, &renderer, config.depth_noise, false).depth;
  for (auto _ : state) {
    const cv::Mat noisy = sim::ApplyDepthNoise(clean, scene.intrinsics, config.depth_noise, 7);
    benchmark::DoNotOptimize(noisy.data);
  }
}

/// Prints DESIGN.md §8 JSON lines instead of Google Benchmark's table.
class JsonLinesReporter : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>& runs) override {
    stowsim::bench::ForMinAndMedian(runs, [](const Run& run, const std::string& agg) {
      const double ms = run.GetAdjustedRealTime();  // in the run's time unit (ms)
      std::printf(
          "{\"name\": \"%s_ms_%s\", \"value\": %.3f, \"unit\": \"ms\", \"conditions\": "
          "{\"family\": \"%s\", \"hardware_threads\": %u, \"repetitions\": %lld}}\n",
          run.run_name.function_name.c_str(), agg.c_str(), ms, g_family.c_str(),
          std::thread::hardware_concurrency(), static_cast<long long>(run.repetitions));
    });
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args = stowsim::bench::TakeFamilyAndScenes(argc, argv, &g_family, &g_scenes);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  // Each repetition of the scene benchmark settles one fresh seed.
  stowsim::bench::WithMinAndMedian(
      benchmark::RegisterBenchmark("settle_default_scene", BM_GenerateScene), g_scenes)
      ->Iterations(1)
      ->Unit(benchmark::kMillisecond);
  const std::pair<const char*, void (*)(benchmark::State&)> views[] = {
      {"render_view_640x480", &BM_RenderView},
      {"depth_noise_640x480", &BM_DepthNoise},
      {"render_view_640x480_with_noise", &BM_RenderViewWithNoise}};
  for (const auto& [name, fn] : views) {
    stowsim::bench::WithMinAndMedian(benchmark::RegisterBenchmark(name, fn), 5)
        ->Iterations(10)
        ->Unit(benchmark::kMillisecond);
  }
  JsonLinesReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  if (g_totals.scenes > 0) {
    std::printf(
        "{\"name\": \"items_per_scene\", \"value\": %.2f, \"unit\": \"items\", \"conditions\": "
        "{\"family\": \"%s\", \"scenes\": %d}}\n",
        static_cast<double>(g_totals.items) / g_totals.scenes, g_family.c_str(), g_totals.scenes);
    std::printf(
        "{\"name\": \"rejection_rate\", \"value\": %.3f, \"unit\": \"fraction of attempts\", "
        "\"conditions\": {\"family\": \"%s\", \"scenes\": %d, \"attempts\": %d}}\n",
        1.0 - static_cast<double>(g_totals.scenes) / g_totals.attempts, g_family.c_str(),
        g_totals.scenes, g_totals.attempts);
  }
  benchmark::Shutdown();
  return 0;
}
