// Static-cost benchmarks (Google Benchmark): building a CostField for default
// scenes, SDF queries through SdfAll, EvaluateCost per placement, and, as the
// reference the design was measured against, Bullet's GJK/EPA point signed
// distance on a convex item. Single-threaded: every rate is per core. Prints
// one JSON object per result: {"name", "value", "unit", "conditions"}, from the
// minimum and the median over repetitions (timings on shared machines are
// noisy; a rate's "best" comes from the minimum time).
//
//   build/bench/validator_bench [--family scenes/default.yaml] [--scenes 5]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpa2.h>
#include <benchmark/benchmark.h>

#include "bench/bench_util.h"

#include "core/blade.h"
#include "core/rng.h"
#include "sim/scene_config.h"
#include "sim/scene_generator.h"
#include "validator/scene_geometry.h"
#include "validator/static_cost.h"

namespace {

namespace sim = stowsim::sim;
namespace validator = stowsim::validator;
using stowsim::BladePlacement;
using stowsim::BladeSpec;
using stowsim::Rng;

std::string g_family = std::string(STOWSIM_SOURCE_ROOT) + "/scenes/default.yaml";
int g_scenes = 5;
constexpr uint64_t kQueryScene = 7;  // the scene the query benchmarks use
constexpr int kPoints = 100000;
constexpr int kPlacements = 500;

/// What one iteration of a benchmark does, to turn its time into a rate.
struct Work {
  std::string name;  // as printed
  double count = 0;  // operations per iteration
  std::string unit;  // of the rate, e.g. "element queries/s"
  double scale = 0;  // per-operation time: multiply seconds per op by this (1e6: us)
  std::string per_op_unit;
  std::string conditions;  // extra JSON members
};
std::map<std::string, Work> g_work;

const std::vector<validator::CostGeometry>& Geometries() {
  static const std::vector<validator::CostGeometry> geometries = [] {
    const sim::SceneConfig config = sim::LoadSceneConfig(g_family);
    std::vector<validator::CostGeometry> out;
    for (int s = 0; s < g_scenes; ++s) {
      out.push_back(validator::CostGeometryFromScene(sim::GenerateScene(config, s + 1)));
    }
    return out;
  }();
  return geometries;
}

const validator::CostGeometry& QueryGeometry() {
  static const validator::CostGeometry geometry = validator::CostGeometryFromScene(
      sim::GenerateScene(sim::LoadSceneConfig(g_family), kQueryScene));
  return geometry;
}

const BladeSpec& Blade() {
  static const BladeSpec blade =
      stowsim::LoadBladeSpec(std::string(STOWSIM_SOURCE_ROOT) + "/assets/blade.urdf");
  return blade;
}

/// Placements like the strategies enumerate: straight in from the opening,
/// anywhere across it, rolled, extended up to the back wall.
std::vector<BladePlacement> RandomPlacements(const validator::CostGeometry& g, int count,
                                             uint64_t seed) {
  Rng rng(seed);
  std::vector<BladePlacement> out;
  for (int i = 0; i < count; ++i) {
    out.push_back(stowsim::StraightPlacement(
        rng.Uniform(-0.02, 0.02), rng.Uniform(-g.width / 2 + 0.01, g.width / 2 - 0.01),
        rng.Uniform(0.03, g.height - 0.03), rng.Uniform(-M_PI / 2, M_PI / 2),
        rng.Uniform(0.05, std::min(Blade().max_extension, g.depth))));
  }
  return out;
}

void BM_BuildCostField(benchmark::State& state) {
  const auto& geometries = Geometries();
  for (auto _ : state) {
    for (const validator::CostGeometry& g : geometries) {
      const validator::CostField field(g);
      benchmark::DoNotOptimize(field.num_elements());
    }
  }
}

/// SdfAll over a fixed point set: uniform over the bin interior and 3 cm in
/// front of it (range 0), or every sample of random blade placements (range 1).
void BM_SdfAll(benchmark::State& state) {
  const validator::CostGeometry& g = QueryGeometry();
  const validator::CostField field(g);
  std::vector<Eigen::Vector3d> points;
  if (state.range(0) == 0) {
    Rng rng(11);
    for (int i = 0; i < kPoints; ++i) {
      points.emplace_back(rng.Uniform(-0.03, g.depth), rng.Uniform(-g.width / 2, g.width / 2),
                          rng.Uniform(0, g.height));
    }
  } else {
    for (const BladePlacement& p : RandomPlacements(g, 400, 12)) {
      for (const Eigen::Vector3d& s : stowsim::BladeSamples(Blade(), p)) points.push_back(s);
    }
  }
  std::vector<double> phi(field.num_elements());
  for (auto _ : state) {
    for (const Eigen::Vector3d& p : points) {
      field.SdfAll(p, phi.data());
      benchmark::DoNotOptimize(phi.data());
    }
  }
  g_work["sdf_all/points:" + std::to_string(state.range(0))] = {
      state.range(0) == 0 ? "sdf_all_uniform_points" : "sdf_all_blade_samples",
      static_cast<double>(points.size()) * field.num_elements(),
      "element queries/s",
      1e9,
      "ns per element query",
      "\"points\": " + std::to_string(points.size()) +
          ", \"elements\": " + std::to_string(field.num_elements()) + ", \"point_set\": \"" +
          (state.range(0) == 0 ? "uniform in the bin and 3 cm in front"
                               : "samples of random blade placements") +
          "\""};
}

void BM_EvaluateCost(benchmark::State& state) {
  const validator::CostGeometry& g = QueryGeometry();
  const validator::CostField field(g);
  const std::vector<BladePlacement> placements = RandomPlacements(g, kPlacements, 13);
  const auto strategy = static_cast<validator::Strategy>(state.range(0));
  for (auto _ : state) {
    for (const BladePlacement& p : placements) {
      benchmark::DoNotOptimize(validator::EvaluateCost(field, Blade(), p, strategy).total);
    }
  }
  g_work["evaluate_cost/strategy:" + std::to_string(state.range(0))] = {
      std::string("evaluate_cost_") + stowsim::Name(strategy),
      kPlacements,
      "placements/s",
      1e6,
      "us per placement",
      "\"placements\": " + std::to_string(kPlacements) +
          ", \"elements\": " + std::to_string(field.num_elements())};
}

/// Points within the band of the first item's bounding box, for the two
/// single-item benchmarks below.
std::vector<Eigen::Vector3d> PointsNearFirstItem() {
  const Eigen::AlignedBox3d box = QueryGeometry().items.at(0).Bounds();
  Rng rng(14);
  std::vector<Eigen::Vector3d> points;
  const double band = validator::CostField::kExactBand;
  for (int i = 0; i < 20000; ++i) {
    points.emplace_back(rng.Uniform(box.min().x() - band, box.max().x() + band),
                        rng.Uniform(box.min().y() - band, box.max().y() + band),
                        rng.Uniform(box.min().z() - band, box.max().z() + band));
  }
  return points;
}

/// Reference: Bullet's GJK/EPA signed distance of a point to the first item's
/// convex hull (exact only for convex items).
void BM_BulletGjkPointSdf(benchmark::State& state) {
  const stowsim::TriangleMesh& item = QueryGeometry().items.at(0);
  btConvexHullShape hull;
  for (const Eigen::Vector3d& v : item.vertices)
    hull.addPoint(btVector3(v.x(), v.y(), v.z()), false);
  hull.recalcLocalAabb();
  hull.setMargin(0);
  btTransform identity;
  identity.setIdentity();
  const std::vector<Eigen::Vector3d> points = PointsNearFirstItem();
  for (auto _ : state) {
    for (const Eigen::Vector3d& p : points) {
      btGjkEpaSolver2::sResults results;
      benchmark::DoNotOptimize(btGjkEpaSolver2::SignedDistance(btVector3(p.x(), p.y(), p.z()), 0,
                                                               &hull, identity, results));
    }
  }
  g_work["reference_bullet_gjk_point_sdf"] = {"reference_bullet_gjk_point_sdf",
                                              static_cast<double>(points.size()),
                                              "queries/s",
                                              1e9,
                                              "ns per query",
                                              "\"points\": \"within the band of item 0's box\""};
}

/// The same points through CostField::Sdf of that item.
void BM_CostFieldItemSdf(benchmark::State& state) {
  const validator::CostField field(QueryGeometry());
  const std::vector<Eigen::Vector3d> points = PointsNearFirstItem();
  for (auto _ : state) {
    for (const Eigen::Vector3d& p : points) {
      benchmark::DoNotOptimize(field.Sdf(validator::CostField::kNumWalls, p));
    }
  }
  g_work["cost_field_item_sdf"] = {
      "cost_field_item_sdf", static_cast<double>(points.size()),
      "queries/s",           1e9,
      "ns per query",        "\"points\": \"within the band of item 0's box\""};
}

/// Prints DESIGN.md §8 JSON lines instead of Google Benchmark's table.
class JsonLinesReporter : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>& runs) override {
    stowsim::bench::ForMinAndMedian(runs, [](const Run& run, const std::string& agg) {
      const double seconds =
          run.GetAdjustedRealTime() / benchmark::GetTimeUnitMultiplier(run.time_unit);
      const std::string common =
          "\"family\": \"" + g_family +
          "\", \"hardware_threads\": " + std::to_string(std::thread::hardware_concurrency()) +
          ", \"threads\": 1, \"repetitions\": " + std::to_string(run.repetitions);
      const std::string& args = run.run_name.args;
      const auto work = g_work.find(run.run_name.function_name + (args.empty() ? "" : "/" + args));
      if (work == g_work.end()) {  // the build benchmark: ms per scene
        std::printf(
            "{\"name\": \"%s_ms_per_scene_%s\", \"value\": %.3f, \"unit\": \"ms\", "
            "\"conditions\": {%s, \"scenes\": %d, \"scene_seeds\": \"1..%d\"}}\n",
            run.run_name.function_name.c_str(), agg.c_str(), 1e3 * seconds / g_scenes,
            common.c_str(), g_scenes, g_scenes);
        return;
      }
      const Work& w = work->second;
      std::printf(
          "{\"name\": \"%s_rate_%s\", \"value\": %.4g, \"unit\": \"%s\", \"conditions\": {%s, "
          "\"scene_seed\": %llu, %s}}\n",
          w.name.c_str(), agg == "min" ? "best" : "median", w.count / seconds, w.unit.c_str(),
          common.c_str(), static_cast<unsigned long long>(kQueryScene), w.conditions.c_str());
      std::printf(
          "{\"name\": \"%s_time_%s\", \"value\": %.4g, \"unit\": \"%s\", \"conditions\": {%s, "
          "\"scene_seed\": %llu, %s}}\n",
          w.name.c_str(), agg.c_str(), w.scale * seconds / w.count, w.per_op_unit.c_str(),
          common.c_str(), static_cast<unsigned long long>(kQueryScene), w.conditions.c_str());
    });
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args = stowsim::bench::TakeFamilyAndScenes(argc, argv, &g_family, &g_scenes);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  stowsim::bench::WithMinAndMedian(
      benchmark::RegisterBenchmark("cost_field_build", BM_BuildCostField), 10)
      ->Iterations(1)
      ->Unit(benchmark::kMillisecond);
  stowsim::bench::WithMinAndMedian(benchmark::RegisterBenchmark("sdf_all", BM_SdfAll), 5)
      ->ArgName("points")
      ->Arg(0)
      ->Arg(1)
      ->Iterations(3)
      ->Unit(benchmark::kMillisecond);
  stowsim::bench::WithMinAndMedian(benchmark::RegisterBenchmark("evaluate_cost", BM_EvaluateCost),
                                   5)
      ->ArgName("strategy")
      ->Arg(static_cast<int>(validator::Strategy::kDirect))
      ->Arg(static_cast<int>(validator::Strategy::kWall))
      ->Iterations(2)
      ->Unit(benchmark::kMillisecond);
  stowsim::bench::WithMinAndMedian(
      benchmark::RegisterBenchmark("reference_bullet_gjk_point_sdf", BM_BulletGjkPointSdf), 5)
      ->Iterations(2)
      ->Unit(benchmark::kMillisecond);
  stowsim::bench::WithMinAndMedian(
      benchmark::RegisterBenchmark("cost_field_item_sdf", BM_CostFieldItemSdf), 5)
      ->Iterations(5)
      ->Unit(benchmark::kMillisecond);
  JsonLinesReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
