// Loading and validating config/replay.yaml (validator/replay.h). One rule
// table serves the YAML reader (its known keys) and CheckReplayConfig.
// Tested in tests/validator/replay_test.cc (the YAML reader and its refusals).
#include <fstream>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "core/config_reader.h"
#include "core/errors.h"
#include "validator/replay.h"

namespace stowsim::validator {
namespace {

/// One field: where it sits in the YAML file, the member it fills and its
/// range. `positive`: strictly above `lo` (which is then 0). `hi_per_timestep`:
/// the upper bound is hi / timestep (the PD bandwidth must stay below the
/// step rate).
struct Rule {
  const char* section;  ///< "" for the top level
  const char* key;
  double ReplayConfig::*field;
  double lo, hi;
  bool positive;
  bool hi_per_timestep = false;
};

/// In reading order: the first bad field is the one reported.
const std::vector<Rule>& Rules() {
  using C = ReplayConfig;
  static const std::vector<Rule> rules = {
      {"", "timestep", &C::timestep, 0, 0.01, true},
      {"blade", "mass", &C::blade_mass, 0, 100, true},
      {"blade", "max_force", &C::blade_max_force, 0, 1e4, true},
      {"blade", "max_torque", &C::blade_max_torque, 0, 1e3, true},
      {"blade", "bandwidth", &C::blade_bandwidth, 0, 0.5, true, true},
      {"blade", "approach_speed", &C::approach_speed, 0, 2, true},
      {"blade", "extend_speed", &C::extend_speed, 0, 2, true},
      {"blade", "seek_speed", &C::seek_speed, 0, 2, true},
      {"blade", "push_speed", &C::push_speed, 0, 2, true},
      {"blade", "angular_speed", &C::angular_speed, 0, 20, true},
      {"blade", "approach_standoff", &C::approach_standoff, 0, 0.5, false},
      {"blade", "position_tolerance", &C::position_tolerance, 0, 0.05, true},
      {"blade", "stall_time", &C::stall_time, 0, 10, false},
      {"blade", "presettle_time", &C::presettle_time, 0, 10, false},
      {"blade", "presettle_max_time", &C::presettle_max_time, 0, 10, false},
      {"blade", "rest_speed", &C::rest_speed, 0, 1, true},
      {"blade", "rest_time", &C::rest_time, 0, 10, false},
      {"blade", "settle_time", &C::settle_time, 0, 10, false},
      {"seek", "wall_force", &C::wall_seek_force, 0, 1e3, true},
      {"seek", "lip_force", &C::lip_seek_force, 0, 1e3, true},
      {"seek", "overtravel", &C::seek_overtravel, 0, 0.2, false},
      {"seek", "follow_force", &C::follow_force, 0, 1e3, true},
      {"seek", "extend_stop_force", &C::extend_stop_force, 0, 1e3, true},
      {"walls", "stiffness", &C::wall_stiffness, 0, 1e6, true},
      {"walls", "item_stiffness", &C::wall_item_stiffness, 0, 1e6, true},
      {"thresholds", "reach_tolerance", &C::reach_tolerance, 0, 0.3, false},
      {"thresholds", "back_push_through", &C::back_push_through, 0, 0.2, true},
      {"thresholds", "lateral_deflection", &C::lateral_deflection, 0, 0.2, true},
      {"thresholds", "item_back_push_through", &C::item_back_push_through, 0, 0.2, true},
      {"thresholds", "item_lateral_deflection", &C::item_lateral_deflection, 0, 0.2, true},
      {"thresholds", "item_damage_force", &C::item_damage_force, 0, 1e5, true},
      {"thresholds", "ejected_margin", &C::ejected_margin, 0, 0.3, false},
      {"thresholds", "topple_deg", &C::topple_deg, 1, 180, false},
  };
  return rules;
}

const char* const kSections[] = {"blade", "seek", "walls", "thresholds"};

double UpperBound(const Rule& r, const ReplayConfig& c) {
  return r.hi_per_timestep ? r.hi / c.timestep : r.hi;
}

std::string FieldOf(const Rule& r) {
  const std::string section = r.section;
  return (section.empty() ? "" : section + ".") + r.key;
}

}  // namespace

OptionChecks CheckReplayConfig(const ReplayConfig& c) {
  OptionChecks checks;
  for (const Rule& r : Rules()) {
    const double v = c.*r.field;
    if (!r.positive || checks.Above(FieldOf(r), v, 0)) {
      checks.InRange(FieldOf(r), v, r.lo, UpperBound(r, c));
    }
  }
  checks.Require(c.stall_time >= 4 * c.timestep, "blade.stall_time", c.stall_time,
                 "must be >= 4 timesteps");
  return checks;
}

ReplayConfig ParseReplayConfig(const std::string& text, const std::string& file) {
  const ConfigNode root = ConfigNode::LoadString(text, file);
  ReplayConfig c;
  if (!root.IsDefined()) return c;  // an empty file: all defaults
  std::set<std::string> top = {"timestep"};
  for (const char* s : kSections) top.insert(s);
  root.RequireKnownKeys(top);
  for (const char* s : kSections) {
    const ConfigNode node = root.Child(s, false);
    if (!node.IsDefined()) continue;
    std::set<std::string> keys;
    for (const Rule& r : Rules()) {
      if (std::string(r.section) == s) keys.insert(r.key);
    }
    node.RequireKnownKeys(keys);
  }
  for (const Rule& r : Rules()) {
    const ConfigNode node = *r.section ? root.Child(r.section, false) : root;
    if (node.IsDefined()) c.*r.field = node.Double(r.key, c.*r.field);
  }
  CheckReplayConfig(c).ThrowInputErrorIfAny(file);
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
