// Calibration aid for the scene families, the production policy and perception
// against the paper's production statistics: generates the scenes of a family
// (seeds FIRST .. FIRST + N - 1), renders and perceives each as `generate` does,
// runs the production policy in one or more variants and prints, per strategy,
// the mix, the executed pose's C_total and violations against the reconstructed
// and the true meshes, and the Oracle's Cov_5 against the reconstruction (the
// five lowest-cost lines of the chosen strategy in the true affordance set).
//   calibration_probe CONFIG FIRST N THREADS [VARIANT ...]
// A VARIANT is a comma-separated list of PolicyOptions overrides on top of the
// family's policy (field=value), "" for the family's own policy. The policy
// plans on the reconstruction, as in `generate`; "on=truth" makes it plan on
// the true meshes instead (data version 1). PROBE_DEBUG=1 prints the first
// variant's scenes where the Oracle finds no valid line on the reconstruction. No physics
// replay: `stowsim generate` + `stowsim calibrate` give that.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "core/parallel.h"
#include "core/share_dir.h"
#include "generator/affordances.h"
#include "generator/episode_builder.h"
#include "generator/perceive.h"
#include "generator/production_policy.h"
#include "sim/renderer.h"
#include "sim/scene.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"
#include "validator/scene_geometry.h"

namespace {

using namespace stowsim;

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[static_cast<size_t>(q * (v.size() - 1) + 0.5)];
}

struct Outcome {
  int strategy = 0;
  double cost_recon = 0, cost_true = 0;
  bool viol_recon = false, viol_true = false;
  bool oracle_cov5 = false;
  bool oracle_empty = false;
  /// Cost by element class against the reconstruction and the truth: side
  /// walls, top, bottom (with the lip), back, items, reach.
  std::array<double, 6> parts_recon{}, parts_true{};
};

constexpr int kParts = 6;
const char* const kPartNames[kParts] = {"side", "top", "bottom", "back", "items", "reach"};

std::array<double, kParts> Parts(const validator::CostBreakdown& b) {
  std::array<double, kParts> p{};
  for (const validator::ElementCost& e : b.elements) {
    const std::string& n = e.name;
    const int k = n == "left" || n == "right" ? 0
                  : n == "top"                ? 1
                  : n == "bottom"             ? 2
                  : n == "back"               ? 3
                                              : 4;
    p[k] += e.cost;
  }
  p[5] = b.reach;
  return p;
}

struct SceneResult {
  double gcu = 0;
  int items = 0;
  std::vector<Outcome> variants;
};

std::map<std::string, double> ParseVariant(const std::string& text,
                                           std::map<std::string, double> base) {
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty() || item == "on=truth") continue;
    const size_t eq = item.find('=');
    if (eq == std::string::npos) {
      std::fprintf(stderr, "calibration_probe: %s: expected field=value\n", item.c_str());
      std::exit(2);
    }
    base[item.substr(0, eq)] = std::atof(item.c_str() + eq + 1);
  }
  return base;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: calibration_probe CONFIG FIRST N THREADS [VARIANT ...]\n");
    return 2;
  }
  const sim::SceneConfig config = sim::LoadSceneConfig(argv[1]);
  const uint64_t first = std::strtoull(argv[2], nullptr, 10);
  const int n = std::atoi(argv[3]);
  const int threads = std::atoi(argv[4]);
  std::vector<std::string> names;
  std::vector<generator::PolicyOptions> variants;
  std::vector<bool> on_recon;
  for (int a = 5; a < argc; ++a) names.push_back(argv[a]);
  if (names.empty()) names.push_back("");
  for (const std::string& v : names) {
    variants.push_back(generator::PolicyOptionsFor(ParseVariant(v, config.policy), config.file));
    on_recon.push_back(v.find("on=truth") == std::string::npos);
  }
  const BladeSpec blade = LoadBladeSpec(BladeUrdfPath());
  std::vector<SceneResult> results(n);
  std::vector<std::unique_ptr<sim::Renderer>> renderers(std::max(1, threads));
  std::mutex print;
  int done = 0;
  ParallelFor(n, threads, [&](size_t i, int worker) {
    if (!renderers[worker]) {
      renderers[worker] =
          std::make_unique<sim::Renderer>(config.intrinsics.width, config.intrinsics.height);
    }
    const uint64_t seed = generator::EpisodeSeed(first, i);
    io::Episode ep;
    ep.seed = seed;
    ep.scene = sim::GenerateScene(config, seed);
    const sim::RenderOutput view =
        sim::RenderScene(ep.scene, renderers[worker].get(), config.depth_noise, true);
    ep.depth = view.depth;
    ep.mask = view.mask;
    const io::EpisodePerception perception = generator::ReconstructEpisode(ep);
    const validator::CostField truth(validator::CostGeometryFromScene(ep.scene));
    const validator::CostField recon = generator::PolicyField(perception, ep.scene.pod);
    const std::vector<io::Affordance> lines =
        generator::EnumerateAffordances(truth, blade, ep.scene.pod.width, ep.scene.pod.height, {});
    SceneResult& r = results[i];
    r.gcu = ep.scene.gcu;
    r.items = static_cast<int>(ep.scene.items.size());
    for (size_t v = 0; v < variants.size(); ++v) {
      Rng rng(Rng::DeriveSeed(seed, 0x706f6c696379ULL));
      const generator::ProductionLabel label = generator::RunProductionPolicy(
          ep.scene, on_recon[v] ? recon : truth, blade, rng, variants[v]);
      const BladePlacement& p = label.trajectory[label.critical_step].placement;
      Outcome out;
      out.strategy = static_cast<int>(label.strategy);
      const validator::CostBreakdown cr = validator::EvaluateCost(recon, blade, p, label.strategy);
      const validator::CostBreakdown ct = validator::EvaluateCost(truth, blade, p, label.strategy);
      out.cost_recon = cr.total;
      out.viol_recon = cr.violation;
      out.cost_true = ct.total;
      out.viol_true = ct.violation;
      out.parts_recon = Parts(cr);
      out.parts_true = Parts(ct);
      const std::vector<int> best = generator::LinesByCost(lines, label.strategy);
      out.oracle_empty = best.empty();
      std::string debug;
      for (size_t k = 0; k < std::min<size_t>(5, best.size()); ++k) {
        const io::Affordance& a = lines[best[k]];
        const BladePlacement q = generator::PlacementOf(a);
        const validator::CostBreakdown b = validator::EvaluateCost(recon, blade, q, label.strategy);
        if (b.valid) out.oracle_cov5 = true;
        char text[256];
        const std::array<double, kParts> parts = Parts(b);
        std::snprintf(text, sizeof text,
                      "    y %.2f z %.2f roll %.0f ext %.2f true %.2f recon %.2f (side %.2f "
                      "bottom %.2f back %.2f items %.2f reach %.2f)\n",
                      a.y, a.z, a.roll * 180 / M_PI, a.extension, a.cost, b.total, parts[0],
                      parts[2], parts[3], parts[4], parts[5]);
        debug += text;
      }
      if (!out.oracle_cov5 && std::getenv("PROBE_DEBUG") != nullptr && v == 0) {
        std::lock_guard<std::mutex> lock(print);
        std::printf("scene %zu (seed %llu) %s: oracle fails on recon\n%s", i,
                    static_cast<unsigned long long>(seed), Name(label.strategy), debug.c_str());
      }
      r.variants.push_back(out);
    }
    std::lock_guard<std::mutex> lock(print);
    if (++done % 25 == 0) std::fprintf(stderr, "%d / %d\n", done, n);
  });

  std::vector<double> gcus, items;
  for (const SceneResult& r : results) {
    gcus.push_back(r.gcu);
    items.push_back(r.items);
  }
  std::printf(
      "%s seeds %llu+0..%d: GCU p10 %.2f median %.2f p90 %.2f min %.2f; items p10 %.0f "
      "median %.0f p90 %.0f\n",
      config.name.c_str(), static_cast<unsigned long long>(first), n - 1, Quantile(gcus, 0.1),
      Quantile(gcus, 0.5), Quantile(gcus, 0.9), Quantile(gcus, 0), Quantile(items, 0.1),
      Quantile(items, 0.5), Quantile(items, 0.9));
  const char* strategy_names[3] = {"Direct", "Corner", "Wall"};
  for (size_t v = 0; v < variants.size(); ++v) {
    std::printf("variant [%s]\n", names[v].c_str());
    std::printf("  %-7s %5s %6s %7s %7s %7s %7s %7s\n", "", "n", "mix", "C_rec", "Vio_rec",
                "C_true", "Vio_tru", "Orc_cov");
    for (int s = 0; s <= 3; ++s) {
      int count = 0, viol_r = 0, viol_t = 0, cov = 0;
      double cr = 0, ct = 0;
      for (const SceneResult& r : results) {
        const Outcome& o = r.variants[v];
        if (s < 3 && o.strategy != s) continue;
        ++count;
        cr += o.cost_recon;
        ct += o.cost_true;
        viol_r += o.viol_recon;
        viol_t += o.viol_true;
        cov += o.oracle_cov5;
      }
      const double c = std::max(1, count);
      std::array<double, kParts> pr{}, pt{};
      for (const SceneResult& r : results) {
        const Outcome& o = r.variants[v];
        if (s < 3 && o.strategy != s) continue;
        for (int k = 0; k < kParts; ++k) {
          pr[k] += o.parts_recon[k] / c;
          pt[k] += o.parts_true[k] / c;
        }
      }
      std::printf("  %-7s %5d %5.1f%% %7.2f %6.1f%% %7.2f %6.1f%% %7.2f |",
                  s < 3 ? strategy_names[s] : "All", count, 100.0 * count / n, cr / c,
                  100.0 * viol_r / c, ct / c, 100.0 * viol_t / c, cov / c);
      for (int k = 0; k < kParts; ++k) std::printf(" %s %.2f/%.2f", kPartNames[k], pr[k], pt[k]);
      std::printf("\n");
    }
  }
  return 0;
}
