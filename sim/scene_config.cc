#include "sim/scene_config.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <set>
#include <sstream>

#include "core/config_reader.h"
#include "sim/internal/item_library.h"

namespace stowsim::sim {
namespace {

namespace fs = std::filesystem;

std::string ResolvePath(const ConfigNode& node, const std::string& key, const std::string& value,
                        const std::string& base_dir) {
  const fs::path p(value);
  if (p.is_absolute()) {
    if (!fs::is_regular_file(p)) node.Fail(key, value, "file does not exist");
    return p.string();
  }
  for (const fs::path& base : {fs::path(base_dir), fs::path(StowsimRoot())}) {
    const fs::path candidate = base / p;
    if (fs::is_regular_file(candidate)) return fs::weakly_canonical(candidate).string();
  }
  node.Fail(key, value,
            "file does not exist (looked in " + base_dir + " and " + StowsimRoot() + ")");
}

void RequirePositiveRange(const ConfigNode& node, const std::string& key, const Range& r) {
  if (!(r.first > 0)) node.Fail(key, std::to_string(r.first), "min must be > 0");
}

}  // namespace

const char* const kPolicyFields[15] = {
    "direct_threshold_cm", "direct_gap",        "direct_wall_clearance",
    "corner_threshold_cm", "wall_threshold_cm", "wall_min_extension",
    "reach_beyond_items",  "noise_lateral",     "noise_height",
    "noise_roll_deg",      "noise_extension",   "direct_lean",
    "corner_approach",     "wall_backoff",      "wall_offset"};

namespace {

ItemFamily ParseFamily(const ConfigNode& f, const SceneConfig& defaults,
                       const std::string& base_dir) {
  f.RequireKnownKeys({"name", "mesh", "weight", "size", "orientation", "yaw_deg", "quarter_turns",
                      "lean_fraction", "lean_deg", "mass", "friction"});
  ItemFamily fam;
  fam.name = f.String("name");
  fam.mesh_path = ResolvePath(f, "mesh", f.String("mesh"), base_dir);
  fam.weight = f.Double("weight", 1.0);
  f.RequireMin("weight", fam.weight, 0.0);
  const ConfigNode size = f.Child("size");
  size.RequireKnownKeys({"x", "y", "z"});
  fam.size_x = size.Range("x");
  fam.size_y = size.Range("y");
  fam.size_z = size.Range("z");
  for (const auto& [key, r] : {std::pair{"x", fam.size_x}, {"y", fam.size_y}, {"z", fam.size_z}}) {
    RequirePositiveRange(size, key, r);
    size.RequireRangeWithin(key, r, 0.0, 0.30);
  }
  const std::string orientation = f.String("orientation", Name(Orientation::kUpright));
  const std::optional<Orientation> parsed = TryParse<Orientation>(orientation);
  if (!parsed) f.Fail("orientation", orientation, OneOfRule<Orientation>());
  fam.orientation = *parsed;
  fam.yaw_deg = f.Double("yaw_deg", 15.0);
  f.RequireInRange("yaw_deg", fam.yaw_deg, 0.0, 90.0);
  fam.quarter_turns = f.Bool("quarter_turns", fam.quarter_turns);
  fam.lean_fraction = f.Double("lean_fraction", fam.lean_fraction);
  f.RequireInRange("lean_fraction", fam.lean_fraction, 0.0, 1.0);
  fam.lean_deg = f.Range("lean_deg", fam.lean_deg);
  f.RequireRangeWithin("lean_deg", fam.lean_deg, 0.0, 45.0);
  fam.mass = f.Range("mass", fam.mass);
  RequirePositiveRange(f, "mass", fam.mass);
  fam.friction = f.Range("friction", fam.friction);
  f.RequireRangeWithin("friction", fam.friction, 0.0, 2.0);
  (void)defaults;
  return fam;
}

void ParseDepthNoise(const ConfigNode& n, DepthNoiseConfig* cfg) {
  if (!n.IsDefined()) return;
  n.RequireKnownKeys({"enabled", "sigma_base", "sigma_quadratic", "sigma_z0", "grazing_start_deg",
                      "grazing_dropout_max", "edge_jump_m", "edge_dropout", "edge_width_px",
                      "quantize", "quant_bf", "quant_subpixel", "min_range_m", "max_range_m"});
  cfg->enabled = n.Bool("enabled", cfg->enabled);
  cfg->sigma_base = n.Double("sigma_base", cfg->sigma_base);
  cfg->sigma_quadratic = n.Double("sigma_quadratic", cfg->sigma_quadratic);
  cfg->sigma_z0 = n.Double("sigma_z0", cfg->sigma_z0);
  cfg->grazing_start_deg = n.Double("grazing_start_deg", cfg->grazing_start_deg);
  cfg->grazing_dropout_max = n.Double("grazing_dropout_max", cfg->grazing_dropout_max);
  cfg->edge_jump_m = n.Double("edge_jump_m", cfg->edge_jump_m);
  cfg->edge_dropout = n.Double("edge_dropout", cfg->edge_dropout);
  cfg->edge_width_px = n.Int("edge_width_px", cfg->edge_width_px);
  cfg->quantize = n.Bool("quantize", cfg->quantize);
  cfg->quant_bf = n.Double("quant_bf", cfg->quant_bf);
  cfg->quant_subpixel = n.Double("quant_subpixel", cfg->quant_subpixel);
  cfg->min_range_m = n.Double("min_range_m", cfg->min_range_m);
  cfg->max_range_m = n.Double("max_range_m", cfg->max_range_m);
  const std::string problem = ValidateDepthNoiseConfig(*cfg);
  if (!problem.empty()) {
    // The validator says "field = value, rule"; prefix the section path.
    const auto eq = problem.find(" = ");
    const auto comma = problem.find(", ", eq == std::string::npos ? 0 : eq);
    if (eq != std::string::npos && comma != std::string::npos) {
      n.Fail(problem.substr(0, eq), problem.substr(eq + 3, comma - eq - 3),
             problem.substr(comma + 2));
    }
    n.Fail("(section)", "invalid", problem);
  }
}

}  // namespace

SceneConfig ParseSceneConfig(const std::string& text, const std::string& file,
                             const std::string& base_dir) {
  const ConfigNode root = ConfigNode::LoadString(text, file);
  if (!root.IsDefined()) root.Fail("(document)", "empty", "must be a YAML map");
  root.RequireKnownKeys(
      {"name", "pod", "walls", "items", "settle", "camera", "light", "depth_noise", "policy"});
  SceneConfig cfg;
  cfg.file = file;
  cfg.name = root.String("name");

  const ConfigNode pod = root.Child("pod");
  pod.RequireKnownKeys({"description", "width", "height", "depth"});
  cfg.pod_description =
      ResolvePath(pod, "description", pod.String("description", "assets/pod.urdf"), base_dir);
  cfg.pod = LoadPodDescription(cfg.pod_description);
  cfg.width = pod.Range("width");
  cfg.height = pod.Range("height");
  cfg.depth = pod.Range("depth");
  // The voxel grid of DESIGN.md §3 covers 0.30 m in every direction.
  pod.RequireRangeWithin("width", cfg.width, 0.10, 0.30);
  pod.RequireRangeWithin("height", cfg.height, 0.10, 0.30);
  pod.RequireRangeWithin("depth", cfg.depth, 0.10, 0.30);

  const ConfigNode walls = root.Child("walls", false);
  if (walls.IsDefined()) {
    walls.RequireKnownKeys({"nodes", "stiffness", "spread", "max_deflection", "response_rounds",
                            "bulge", "inward_fraction"});
    cfg.wall_nodes = walls.Int("nodes", cfg.wall_nodes);
    walls.RequireInRange("nodes", cfg.wall_nodes, 4, 64);
    cfg.wall_stiffness = walls.Double("stiffness", cfg.wall_stiffness);
    walls.RequireInRange("stiffness", cfg.wall_stiffness, 1.0, 1e6);
    cfg.wall_spread = walls.Double("spread", cfg.wall_spread);
    walls.RequireInRange("spread", cfg.wall_spread, 0.005, 0.3);
    cfg.wall_max_deflection = walls.Double("max_deflection", cfg.wall_max_deflection);
    walls.RequireInRange("max_deflection", cfg.wall_max_deflection, 0.0, 0.07);
    cfg.wall_response_rounds = walls.Int("response_rounds", cfg.wall_response_rounds);
    walls.RequireInRange("response_rounds", cfg.wall_response_rounds, 0, 10);
    cfg.wall_bulge = walls.Range("bulge", cfg.wall_bulge);
    walls.RequireRangeWithin("bulge", cfg.wall_bulge, 0.0, 0.06);
    cfg.wall_inward_fraction = walls.Double("inward_fraction", cfg.wall_inward_fraction);
    walls.RequireInRange("inward_fraction", cfg.wall_inward_fraction, 0.0, 1.0);
  }

  const ConfigNode items = root.Child("items");
  items.RequireKnownKeys({"count", "families", "packing", "gcu", "gaps"});
  const Range count = items.Range("count");
  if (count.first != static_cast<int>(count.first) ||
      count.second != static_cast<int>(count.second)) {
    items.Fail("count", std::to_string(count.first), "must be integers");
  }
  if (count.first < 1)
    items.Fail("count", std::to_string(static_cast<int>(count.first)), "must be >= 1");
  items.RequireRangeWithin("count", count, 1, 60);
  cfg.count = {static_cast<int>(count.first), static_cast<int>(count.second)};
  cfg.packing = items.String("packing", cfg.packing);
  if (cfg.packing != "random" && cfg.packing != "dense") {
    items.Fail("packing", cfg.packing, "must be random or dense");
  }
  cfg.gcu = items.Range("gcu", cfg.gcu);
  items.RequireRangeWithin("gcu", cfg.gcu, 0.0, 1.0);
  const ConfigNode gaps = items.Child("gaps", false);
  if (gaps.IsDefined()) {
    if (cfg.packing != "dense") items.Fail("gaps", "(set)", "needs packing: dense");
    gaps.RequireKnownKeys({"count", "width", "height", "wall_fraction", "probability"});
    const Range gap_count = gaps.Range("count");
    if (gap_count.first != static_cast<int>(gap_count.first) ||
        gap_count.second != static_cast<int>(gap_count.second)) {
      gaps.Fail("count", std::to_string(gap_count.first), "must be integers");
    }
    gaps.RequireRangeWithin("count", gap_count, 0, 4);
    cfg.gap_count = {static_cast<int>(gap_count.first), static_cast<int>(gap_count.second)};
    cfg.gap_width = gaps.Range("width", cfg.gap_width);
    RequirePositiveRange(gaps, "width", cfg.gap_width);
    gaps.RequireRangeWithin("width", cfg.gap_width, 0.0, 0.15);
    cfg.gap_height = gaps.Range("height", cfg.gap_height);
    RequirePositiveRange(gaps, "height", cfg.gap_height);
    gaps.RequireRangeWithin("height", cfg.gap_height, 0.0, 0.30);
    cfg.gap_wall_fraction = gaps.Double("wall_fraction", cfg.gap_wall_fraction);
    gaps.RequireInRange("wall_fraction", cfg.gap_wall_fraction, 0.0, 1.0);
    cfg.gap_probability = gaps.Double("probability", cfg.gap_probability);
    gaps.RequireInRange("probability", cfg.gap_probability, 0.0, 1.0);
  }
  const ConfigNode families = items.Child("families");
  if (!families.IsSequence() || families.size() == 0) {
    items.Fail("families", "(empty)", "must be a non-empty list");
  }
  double total_weight = 0;
  for (size_t i = 0; i < families.size(); ++i) {
    cfg.families.push_back(ParseFamily(families[i], cfg, base_dir));
    internal::GetUnitMesh(cfg.families.back().mesh_path);  // fails now on a bad mesh
    total_weight += cfg.families.back().weight;
  }
  if (!(total_weight > 0))
    items.Fail("families", "all weights 0", "at least one weight must be > 0");

  const ConfigNode settle = root.Child("settle", false);
  if (settle.IsDefined()) {
    settle.RequireKnownKeys({"timestep", "max_steps", "rest_linear", "rest_angular", "rest_steps",
                             "max_attempts", "max_penetration"});
    cfg.timestep = settle.Double("timestep", cfg.timestep);
    settle.RequireInRange("timestep", cfg.timestep, 1e-4, 0.02);
    cfg.max_steps = settle.Int("max_steps", cfg.max_steps);
    settle.RequireInRange("max_steps", cfg.max_steps, 1, 100000);
    cfg.rest_linear = settle.Double("rest_linear", cfg.rest_linear);
    settle.RequireMin("rest_linear", cfg.rest_linear, 0.0);
    cfg.rest_angular = settle.Double("rest_angular", cfg.rest_angular);
    settle.RequireMin("rest_angular", cfg.rest_angular, 0.0);
    cfg.rest_steps = settle.Int("rest_steps", cfg.rest_steps);
    settle.RequireInRange("rest_steps", cfg.rest_steps, 1, 10000);
    cfg.max_attempts = settle.Int("max_attempts", cfg.max_attempts);
    settle.RequireInRange("max_attempts", cfg.max_attempts, 1, 1000);
    cfg.max_penetration = settle.Double("max_penetration", cfg.max_penetration);
    settle.RequireInRange("max_penetration", cfg.max_penetration, 0.0, 0.02);
  }

  const ConfigNode camera = root.Child("camera", false);
  if (camera.IsDefined()) {
    camera.RequireKnownKeys({"width", "height", "fx", "fy", "cx", "cy", "eye", "target",
                             "jitter_position", "jitter_rotation_deg"});
    CameraIntrinsics& k = cfg.intrinsics;
    k.width = camera.Int("width", k.width);
    camera.RequireInRange("width", k.width, 16, 4096);
    k.height = camera.Int("height", k.height);
    camera.RequireInRange("height", k.height, 16, 4096);
    k.fx = camera.Double("fx", k.fx * k.width / 640.0);
    camera.RequireMin("fx", k.fx, 1.0);
    k.fy = camera.Double("fy", k.fy * k.width / 640.0);
    camera.RequireMin("fy", k.fy, 1.0);
    k.cx = camera.Double("cx", (k.width - 1) / 2.0);
    camera.RequireInRange("cx", k.cx, 0.0, k.width - 1.0);
    k.cy = camera.Double("cy", (k.height - 1) / 2.0);
    camera.RequireInRange("cy", k.cy, 0.0, k.height - 1.0);
    cfg.eye = camera.Vec3("eye", cfg.eye);
    cfg.target = camera.Vec3("target", cfg.target);
    if (cfg.eye[0] >= 0) {
      camera.Fail("eye", std::to_string(cfg.eye[0]), "x must be < 0 (in front of the opening)");
    }
    cfg.jitter_position = camera.Double("jitter_position", cfg.jitter_position);
    camera.RequireInRange("jitter_position", cfg.jitter_position, 0.0, 0.1);
    cfg.jitter_rotation_deg = camera.Double("jitter_rotation_deg", cfg.jitter_rotation_deg);
    camera.RequireInRange("jitter_rotation_deg", cfg.jitter_rotation_deg, 0.0, 20.0);
  }

  const ConfigNode light = root.Child("light", false);
  if (light.IsDefined()) {
    light.RequireKnownKeys({"intensity", "ambient", "jitter_deg"});
    cfg.light_intensity = light.Range("intensity", cfg.light_intensity);
    light.RequireRangeWithin("intensity", cfg.light_intensity, 0.0, 2.0);
    cfg.light_ambient = light.Range("ambient", cfg.light_ambient);
    light.RequireRangeWithin("ambient", cfg.light_ambient, 0.0, 1.0);
    cfg.light_jitter_deg = light.Double("jitter_deg", cfg.light_jitter_deg);
    light.RequireInRange("jitter_deg", cfg.light_jitter_deg, 0.0, 90.0);
  }

  ParseDepthNoise(root.Child("depth_noise", false), &cfg.depth_noise);
  const ConfigNode policy = root.Child("policy", false);
  if (policy.IsDefined()) {
    policy.RequireKnownKeys(
        std::set<std::string>(std::begin(kPolicyFields), std::end(kPolicyFields)));
    for (const char* key : kPolicyFields) {
      if (policy.Has(key)) cfg.policy[key] = policy.Double(key);
    }
  }
  return cfg;
}

SceneConfig LoadSceneConfig(const std::string& path) {
  const ConfigNode probe = ConfigNode::LoadFile(path);  // readable and valid YAML
  (void)probe;
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const std::string base = fs::path(path).parent_path().string();
  return ParseSceneConfig(text.str(), path, base.empty() ? "." : base);
}

}  // namespace stowsim::sim
