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

/// The required [min, max] pair `key` of whole numbers.
std::pair<int, int> IntegerRange(const ConfigNode& node, const std::string& key) {
  const Range r = node.Range(key);
  if (r.first != static_cast<int>(r.first) || r.second != static_cast<int>(r.second)) {
    node.Fail(key, std::to_string(r.first), "must be integers");
  }
  return {static_cast<int>(r.first), static_cast<int>(r.second)};
}

}  // namespace

const char* const kPolicyFields[15] = {
    "direct_threshold_cm", "direct_gap",        "direct_wall_clearance",
    "corner_threshold_cm", "wall_threshold_cm", "wall_min_extension",
    "reach_beyond_items",  "noise_lateral",     "noise_height",
    "noise_roll_deg",      "noise_extension",   "direct_lean",
    "corner_approach",     "wall_backoff",      "wall_offset"};

namespace {

// Parsing: YAML -> SceneConfig. Types, required and unknown keys, names and
// files are refused here; the values' ranges are CheckSceneConfig's.

ItemFamily ParseFamily(const ConfigNode& f, const std::string& base_dir) {
  f.RequireKnownKeys({"name", "mesh", "weight", "size", "orientation", "yaw_deg", "quarter_turns",
                      "lean_fraction", "lean_deg", "mass", "friction"});
  ItemFamily fam;
  fam.name = f.String("name");
  fam.mesh_path = ResolvePath(f, "mesh", f.String("mesh"), base_dir);
  fam.weight = f.Double("weight", 1.0);
  const ConfigNode size = f.Child("size");
  size.RequireKnownKeys({"x", "y", "z"});
  fam.size_x = size.Range("x");
  fam.size_y = size.Range("y");
  fam.size_z = size.Range("z");
  const std::string orientation = f.String("orientation", Name(Orientation::kUpright));
  const std::optional<Orientation> parsed = TryParse<Orientation>(orientation);
  if (!parsed) f.Fail("orientation", orientation, OneOfRule<Orientation>());
  fam.orientation = *parsed;
  fam.yaw_deg = f.Double("yaw_deg", 15.0);
  fam.quarter_turns = f.Bool("quarter_turns", fam.quarter_turns);
  fam.lean_fraction = f.Double("lean_fraction", fam.lean_fraction);
  fam.lean_deg = f.Range("lean_deg", fam.lean_deg);
  fam.mass = f.Range("mass", fam.mass);
  fam.friction = f.Range("friction", fam.friction);
  return fam;
}

void ParsePod(const ConfigNode& pod, const std::string& base_dir, SceneConfig* cfg) {
  pod.RequireKnownKeys({"description", "width", "height", "depth"});
  cfg->pod_description =
      ResolvePath(pod, "description", pod.String("description", "assets/pod.urdf"), base_dir);
  cfg->pod = LoadPodDescription(cfg->pod_description);
  cfg->width = pod.Range("width");
  cfg->height = pod.Range("height");
  cfg->depth = pod.Range("depth");
}

void ParseWalls(const ConfigNode& walls, SceneConfig* cfg) {
  if (!walls.IsDefined()) return;
  walls.RequireKnownKeys({"nodes", "stiffness", "spread", "max_deflection", "response_rounds",
                          "bulge", "inward_fraction"});
  cfg->wall_nodes = walls.Int("nodes", cfg->wall_nodes);
  cfg->wall_stiffness = walls.Double("stiffness", cfg->wall_stiffness);
  cfg->wall_spread = walls.Double("spread", cfg->wall_spread);
  cfg->wall_max_deflection = walls.Double("max_deflection", cfg->wall_max_deflection);
  cfg->wall_response_rounds = walls.Int("response_rounds", cfg->wall_response_rounds);
  cfg->wall_bulge = walls.Range("bulge", cfg->wall_bulge);
  cfg->wall_inward_fraction = walls.Double("inward_fraction", cfg->wall_inward_fraction);
}

void ParseGaps(const ConfigNode& items, SceneConfig* cfg) {
  const ConfigNode gaps = items.Child("gaps", false);
  if (!gaps.IsDefined()) return;
  if (cfg->packing != "dense") items.Fail("gaps", "(set)", "needs packing: dense");
  gaps.RequireKnownKeys({"count", "width", "height", "wall_fraction", "probability"});
  cfg->gap_count = IntegerRange(gaps, "count");
  cfg->gap_width = gaps.Range("width", cfg->gap_width);
  cfg->gap_height = gaps.Range("height", cfg->gap_height);
  cfg->gap_wall_fraction = gaps.Double("wall_fraction", cfg->gap_wall_fraction);
  cfg->gap_probability = gaps.Double("probability", cfg->gap_probability);
}

void ParseItems(const ConfigNode& items, const std::string& base_dir, SceneConfig* cfg) {
  items.RequireKnownKeys({"count", "families", "packing", "gcu", "gaps"});
  cfg->count = IntegerRange(items, "count");
  cfg->packing = items.String("packing", cfg->packing);
  if (cfg->packing != "random" && cfg->packing != "dense") {
    items.Fail("packing", cfg->packing, "must be random or dense");
  }
  cfg->gcu = items.Range("gcu", cfg->gcu);
  ParseGaps(items, cfg);
  const ConfigNode families = items.Child("families");
  if (!families.IsSequence() || families.size() == 0) {
    items.Fail("families", "(empty)", "must be a non-empty list");
  }
  for (size_t i = 0; i < families.size(); ++i) {
    cfg->families.push_back(ParseFamily(families[i], base_dir));
    internal::GetUnitMesh(cfg->families.back().mesh_path);  // fails now on a bad mesh
  }
}

void ParseSettle(const ConfigNode& settle, SceneConfig* cfg) {
  if (!settle.IsDefined()) return;
  settle.RequireKnownKeys({"timestep", "max_steps", "rest_linear", "rest_angular", "rest_steps",
                           "max_attempts", "max_penetration"});
  cfg->timestep = settle.Double("timestep", cfg->timestep);
  cfg->max_steps = settle.Int("max_steps", cfg->max_steps);
  cfg->rest_linear = settle.Double("rest_linear", cfg->rest_linear);
  cfg->rest_angular = settle.Double("rest_angular", cfg->rest_angular);
  cfg->rest_steps = settle.Int("rest_steps", cfg->rest_steps);
  cfg->max_attempts = settle.Int("max_attempts", cfg->max_attempts);
  cfg->max_penetration = settle.Double("max_penetration", cfg->max_penetration);
}

void ParseCamera(const ConfigNode& camera, SceneConfig* cfg) {
  if (!camera.IsDefined()) return;
  camera.RequireKnownKeys({"width", "height", "fx", "fy", "cx", "cy", "eye", "target",
                           "jitter_position", "jitter_rotation_deg"});
  CameraIntrinsics& k = cfg->intrinsics;
  k.width = camera.Int("width", k.width);
  k.height = camera.Int("height", k.height);
  // Focal lengths scale with the width; the principal point is the centre.
  k.fx = camera.Double("fx", k.fx * k.width / 640.0);
  k.fy = camera.Double("fy", k.fy * k.width / 640.0);
  k.cx = camera.Double("cx", (k.width - 1) / 2.0);
  k.cy = camera.Double("cy", (k.height - 1) / 2.0);
  cfg->eye = camera.Vec3("eye", cfg->eye);
  cfg->target = camera.Vec3("target", cfg->target);
  cfg->jitter_position = camera.Double("jitter_position", cfg->jitter_position);
  cfg->jitter_rotation_deg = camera.Double("jitter_rotation_deg", cfg->jitter_rotation_deg);
}

void ParseLight(const ConfigNode& light, SceneConfig* cfg) {
  if (!light.IsDefined()) return;
  light.RequireKnownKeys({"intensity", "ambient", "jitter_deg"});
  cfg->light_intensity = light.Range("intensity", cfg->light_intensity);
  cfg->light_ambient = light.Range("ambient", cfg->light_ambient);
  cfg->light_jitter_deg = light.Double("jitter_deg", cfg->light_jitter_deg);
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
}

void ParsePolicy(const ConfigNode& policy, SceneConfig* cfg) {
  if (!policy.IsDefined()) return;
  policy.RequireKnownKeys(
      std::set<std::string>(std::begin(kPolicyFields), std::end(kPolicyFields)));
  for (const char* key : kPolicyFields) {
    if (policy.Has(key)) cfg->policy[key] = policy.Double(key);
  }
}

// Checking: the rules of the parsed values, fields named as in the file.

/// A [min, max] pair whose min must be > 0 (sizes, masses, gaps).
bool PositiveRange(const std::string& field, const Range& r, OptionChecks* checks) {
  return checks->Require(r.first > 0, field, std::to_string(r.first), "min must be > 0");
}

OptionChecks CheckFamily(const ItemFamily& fam) {
  OptionChecks checks;
  checks.AtLeast("weight", fam.weight, 0.0);
  for (const auto& [axis, r] : {std::pair{"x", fam.size_x}, {"y", fam.size_y}, {"z", fam.size_z}}) {
    const std::string field = std::string("size.") + axis;
    if (PositiveRange(field, r, &checks)) checks.RangeWithin(field, r, 0.0, 0.30);
  }
  checks.InRange("yaw_deg", fam.yaw_deg, 0.0, 90.0);
  checks.InRange("lean_fraction", fam.lean_fraction, 0.0, 1.0);
  checks.RangeWithin("lean_deg", fam.lean_deg, 0.0, 45.0);
  PositiveRange("mass", fam.mass, &checks);
  checks.RangeWithin("friction", fam.friction, 0.0, 2.0);
  return checks;
}

void CheckPodAndWalls(const SceneConfig& c, OptionChecks* checks) {
  // The voxel grid of DESIGN.md §3 covers 0.30 m in every direction.
  checks->RangeWithin("pod.width", c.width, 0.10, 0.30);
  checks->RangeWithin("pod.height", c.height, 0.10, 0.30);
  checks->RangeWithin("pod.depth", c.depth, 0.10, 0.30);
  checks->InRange("walls.nodes", c.wall_nodes, 4, 64);
  checks->InRange("walls.stiffness", c.wall_stiffness, 1.0, 1e6);
  checks->InRange("walls.spread", c.wall_spread, 0.005, 0.3);
  checks->InRange("walls.max_deflection", c.wall_max_deflection, 0.0, 0.07);
  checks->InRange("walls.response_rounds", c.wall_response_rounds, 0, 10);
  checks->RangeWithin("walls.bulge", c.wall_bulge, 0.0, 0.06);
  checks->InRange("walls.inward_fraction", c.wall_inward_fraction, 0.0, 1.0);
}

void CheckItems(const SceneConfig& c, OptionChecks* checks) {
  if (checks->Require(c.count.first >= 1, "items.count", std::to_string(c.count.first),
                      "must be >= 1")) {
    checks->RangeWithin("items.count", {c.count.first, c.count.second}, 1, 60);
  }
  checks->RangeWithin("items.gcu", c.gcu, 0.0, 1.0);
  checks->RangeWithin("items.gaps.count", {c.gap_count.first, c.gap_count.second}, 0, 4);
  if (PositiveRange("items.gaps.width", c.gap_width, checks)) {
    checks->RangeWithin("items.gaps.width", c.gap_width, 0.0, 0.15);
  }
  if (PositiveRange("items.gaps.height", c.gap_height, checks)) {
    checks->RangeWithin("items.gaps.height", c.gap_height, 0.0, 0.30);
  }
  checks->InRange("items.gaps.wall_fraction", c.gap_wall_fraction, 0.0, 1.0);
  checks->InRange("items.gaps.probability", c.gap_probability, 0.0, 1.0);
  double total_weight = 0;
  for (size_t i = 0; i < c.families.size(); ++i) {
    checks->Include("items.families[" + std::to_string(i) + "]", CheckFamily(c.families[i]));
    total_weight += c.families[i].weight;
  }
  checks->Require(total_weight > 0, "items.families", "all weights 0",
                  "at least one weight must be > 0");
}

void CheckSettleCameraLight(const SceneConfig& c, OptionChecks* checks) {
  checks->InRange("settle.timestep", c.timestep, 1e-4, 0.02);
  checks->InRange("settle.max_steps", c.max_steps, 1, 100000);
  checks->AtLeast("settle.rest_linear", c.rest_linear, 0.0);
  checks->AtLeast("settle.rest_angular", c.rest_angular, 0.0);
  checks->InRange("settle.rest_steps", c.rest_steps, 1, 10000);
  checks->InRange("settle.max_attempts", c.max_attempts, 1, 1000);
  checks->InRange("settle.max_penetration", c.max_penetration, 0.0, 0.02);
  const CameraIntrinsics& k = c.intrinsics;
  checks->InRange("camera.width", k.width, 16, 4096);
  checks->InRange("camera.height", k.height, 16, 4096);
  checks->AtLeast("camera.fx", k.fx, 1.0);
  checks->AtLeast("camera.fy", k.fy, 1.0);
  checks->InRange("camera.cx", k.cx, 0.0, k.width - 1.0);
  checks->InRange("camera.cy", k.cy, 0.0, k.height - 1.0);
  checks->Require(c.eye[0] < 0, "camera.eye", std::to_string(c.eye[0]),
                  "x must be < 0 (in front of the opening)");
  checks->InRange("camera.jitter_position", c.jitter_position, 0.0, 0.1);
  checks->InRange("camera.jitter_rotation_deg", c.jitter_rotation_deg, 0.0, 20.0);
  checks->RangeWithin("light.intensity", c.light_intensity, 0.0, 2.0);
  checks->RangeWithin("light.ambient", c.light_ambient, 0.0, 1.0);
  checks->InRange("light.jitter_deg", c.light_jitter_deg, 0.0, 90.0);
}

}  // namespace

OptionChecks CheckSceneConfig(const SceneConfig& config) {
  OptionChecks checks;
  CheckPodAndWalls(config, &checks);
  CheckItems(config, &checks);
  CheckSettleCameraLight(config, &checks);
  checks.Include("depth_noise", CheckDepthNoiseConfig(config.depth_noise));
  return checks;
}

SceneConfig ParseSceneConfig(const std::string& text, const std::string& file,
                             const std::string& base_dir) {
  const ConfigNode root = ConfigNode::LoadString(text, file);
  if (!root.IsDefined()) root.Fail("(document)", "empty", "must be a YAML map");
  root.RequireKnownKeys(
      {"name", "pod", "walls", "items", "settle", "camera", "light", "depth_noise", "policy"});
  SceneConfig cfg;
  cfg.file = file;
  cfg.name = root.String("name");
  ParsePod(root.Child("pod"), base_dir, &cfg);
  ParseWalls(root.Child("walls", false), &cfg);
  ParseItems(root.Child("items"), base_dir, &cfg);
  ParseSettle(root.Child("settle", false), &cfg);
  ParseCamera(root.Child("camera", false), &cfg);
  ParseLight(root.Child("light", false), &cfg);
  ParseDepthNoise(root.Child("depth_noise", false), &cfg.depth_noise);
  ParsePolicy(root.Child("policy", false), &cfg);
  CheckSceneConfig(cfg).ThrowInputErrorIfAny(file);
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
