// Loading and validating config/replay.yaml (validator/replay.h).
#include <fstream>
#include <sstream>

#include "core/config_reader.h"
#include "core/errors.h"
#include "validator/replay.h"

namespace stowsim::validator {
namespace {

std::string Text(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

/// Reads `key` into *v when present and checks lo <= v <= hi.
void Read(const ConfigNode& node, const std::string& key, double lo, double hi, double* v) {
  if (!node.IsDefined()) return;
  *v = node.Double(key, *v);
  node.RequireInRange(key, *v, lo, hi);
}

/// A strictly positive value below `hi`.
void ReadPositive(const ConfigNode& node, const std::string& key, double hi, double* v) {
  if (!node.IsDefined()) return;
  *v = node.Double(key, *v);
  if (!(*v > 0)) node.Fail(key, Text(*v), "must be > 0");
  node.RequireInRange(key, *v, 0, hi);
}

}  // namespace

ReplayConfig ParseReplayConfig(const std::string& text, const std::string& file) {
  const ConfigNode root = ConfigNode::LoadString(text, file);
  ReplayConfig c;
  if (!root.IsDefined()) return c;  // an empty file: all defaults
  root.RequireKnownKeys({"timestep", "blade", "seek", "walls", "thresholds"});
  ReadPositive(root, "timestep", 0.01, &c.timestep);

  const ConfigNode blade = root.Child("blade", false);
  if (blade.IsDefined()) {
    blade.RequireKnownKeys({"mass", "max_force", "max_torque", "bandwidth", "approach_speed",
                            "extend_speed", "seek_speed", "push_speed", "angular_speed",
                            "approach_standoff", "position_tolerance", "stall_time",
                            "presettle_time", "settle_time"});
  }
  ReadPositive(blade, "mass", 100, &c.blade_mass);
  ReadPositive(blade, "max_force", 1e4, &c.blade_max_force);
  ReadPositive(blade, "max_torque", 1e3, &c.blade_max_torque);
  ReadPositive(blade, "bandwidth", 0.5 / c.timestep, &c.blade_bandwidth);
  ReadPositive(blade, "approach_speed", 2, &c.approach_speed);
  ReadPositive(blade, "extend_speed", 2, &c.extend_speed);
  ReadPositive(blade, "seek_speed", 2, &c.seek_speed);
  ReadPositive(blade, "push_speed", 2, &c.push_speed);
  ReadPositive(blade, "angular_speed", 20, &c.angular_speed);
  Read(blade, "approach_standoff", 0, 0.5, &c.approach_standoff);
  ReadPositive(blade, "position_tolerance", 0.05, &c.position_tolerance);
  Read(blade, "stall_time", 0, 10, &c.stall_time);
  Read(blade, "presettle_time", 0, 10, &c.presettle_time);
  Read(blade, "settle_time", 0, 10, &c.settle_time);

  const ConfigNode seek = root.Child("seek", false);
  if (seek.IsDefined()) seek.RequireKnownKeys({"wall_force", "lip_force", "overtravel"});
  ReadPositive(seek, "wall_force", 1e3, &c.wall_seek_force);
  ReadPositive(seek, "lip_force", 1e3, &c.lip_seek_force);
  Read(seek, "overtravel", 0, 0.2, &c.seek_overtravel);

  const ConfigNode walls = root.Child("walls", false);
  if (walls.IsDefined()) walls.RequireKnownKeys({"stiffness", "item_stiffness"});
  ReadPositive(walls, "stiffness", 1e6, &c.wall_stiffness);
  ReadPositive(walls, "item_stiffness", 1e6, &c.wall_item_stiffness);

  const ConfigNode t = root.Child("thresholds", false);
  if (t.IsDefined()) {
    t.RequireKnownKeys({"reach_tolerance", "back_push_through", "lateral_deflection",
                        "item_back_push_through", "item_lateral_deflection", "item_damage_force", "ejected_margin", "topple_deg"});
  }
  Read(t, "reach_tolerance", 0, 0.3, &c.reach_tolerance);
  ReadPositive(t, "back_push_through", 0.2, &c.back_push_through);
  ReadPositive(t, "lateral_deflection", 0.2, &c.lateral_deflection);
  ReadPositive(t, "item_back_push_through", 0.2, &c.item_back_push_through);
  ReadPositive(t, "item_lateral_deflection", 0.2, &c.item_lateral_deflection);
  ReadPositive(t, "item_damage_force", 1e5, &c.item_damage_force);
  Read(t, "ejected_margin", 0, 0.3, &c.ejected_margin);
  Read(t, "topple_deg", 1, 180, &c.topple_deg);
  if (c.stall_time < 4 * c.timestep) {
    blade.Fail("stall_time", Text(c.stall_time), "must be >= 4 timesteps");
  }
  return c;
}

ReplayConfig LoadReplayConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) ThrowInputError(path, "file", "(unreadable)", "must be a readable replay config");
  std::stringstream text;
  text << in.rdbuf();
  return ParseReplayConfig(text.str(), path);
}

}  // namespace stowsim::validator
