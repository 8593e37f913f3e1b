// `stowsim scene`: one settled, rendered scene into a folder.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "apps/commands.h"
#include "core/share_dir.h"
#include "io/scene_io.h"
#include "sim/renderer.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"

namespace stowsim::apps {
namespace {

struct SceneOptions {
  std::string config = StowsimRoot() + "/scenes/default.yaml";
  uint64_t seed = 0;
  std::string out;
  int threads = 1;
  bool noise_free = false;
};

int RunScene(const SceneOptions& opt) {
  const sim::SceneConfig config = sim::LoadSceneConfig(opt.config);
  sim::SetRenderThreads(opt.threads);
  const auto t0 = std::chrono::steady_clock::now();
  std::fprintf(stderr, "scene: family %s, seed %llu: settling...\n", config.name.c_str(),
               static_cast<unsigned long long>(opt.seed));
  const sim::Scene scene = sim::GenerateScene(config, opt.seed);
  const auto t1 = std::chrono::steady_clock::now();
  sim::Renderer renderer(scene.intrinsics.width, scene.intrinsics.height);
  const sim::RenderOutput view =
      sim::RenderScene(scene, &renderer, config.depth_noise, !opt.noise_free);
  io::WriteSceneDirectory(scene, view, opt.out);
  const auto t2 = std::chrono::steady_clock::now();
  const auto ms = [](auto a, auto b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  double wall_dev = 0;
  for (double d : scene.wall_deviation) wall_dev = std::max(wall_dev, d);
  std::printf(
      "scene %s seed %llu: %zu items, GCU %.1f %%, largest wall bulge %.1f mm, %d attempt(s)",
      config.name.c_str(), static_cast<unsigned long long>(opt.seed), scene.items.size(),
      100 * scene.gcu, 1e3 * wall_dev, scene.attempts);
  if (scene.rejections.Total() > 0) {
    std::printf(" (rejected:");
    for (const auto& [reason, count] : scene.rejections.by_reason) {
      std::printf(" %d %s;", count, reason.c_str());
    }
    std::printf(")");
  }
  std::printf("\n  settled in %.0f ms (%d steps), rendered and written in %.0f ms%s\n", ms(t0, t1),
              scene.settle_steps, ms(t1, t2), opt.noise_free ? " (noise-free depth)" : "");
  std::printf(
      "  wrote %s/{rgb.png, depth.png, depth_preview.png, mask.png, scene.json, scene.ply}\n",
      opt.out.c_str());
  return 0;
}

}  // namespace

Command AddSceneCommand(CLI::App& root) {
  auto opt = std::make_shared<SceneOptions>();
  CLI::App* scene = root.add_subcommand(
      "scene",
      "Generate one settled scene and render its camera view.\n"
      "Writes rgb.png (8-bit colour), depth.png (16-bit, 0.1 mm units, 0 = no return),\n"
      "mask.png (8-bit instance ids: 0 background, 1-5 walls left/right/top/bottom/back,\n"
      "6 lip, 10+i item i), depth_preview.png (depth in colour, near blue to far red),\n"
      "scene.json and scene.ply into --out.");
  scene->add_option("--config", opt->config, "scene family YAML")->capture_default_str();
  scene->add_option("--seed", opt->seed, "random seed; the same seed gives the same scene")
      ->capture_default_str();
  scene->add_option("--out", opt->out, "output directory (created if missing)")->required();
  scene->add_option("--threads", opt->threads, "rendering threads (results do not depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  scene->add_flag("--noise-free", opt->noise_free, "write depth without the sensor-noise model");
  return {scene, [opt] { return RunScene(*opt); }};
}

}  // namespace stowsim::apps
