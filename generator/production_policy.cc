#include "generator/production_policy.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/errors.h"

namespace stowsim::generator {
namespace {

using validator::EvaluateCost;

struct Candidate {
  double y = 0, z = 0, roll = 0, extension = 0;
  double cost = std::numeric_limits<double>::infinity();
};

BladePlacement Placement(const Candidate& c) {
  return StraightPlacement(kRootX, c.y, c.z, c.roll, c.extension);
}

double CostAt(const validator::CostField& field, const BladeSpec& blade, const Candidate& c,
              validator::Strategy s) {
  return validator::CostTotal(field, blade, Placement(c), s);
}

/// The scene's numbers every rule uses (pod frame, metres).
struct Reach {
  double w2;                // half the pod's width
  double target_extension;  // reach_beyond_items past the items' mean x, within the blade's
  double z_low;             // blade centre height just above the lip
};

Reach ReachOf(const PodGeometry& pod, const validator::CostField& field, const BladeSpec& blade,
              const PolicyOptions& o) {
  Reach r;
  r.w2 = pod.width / 2;
  r.target_extension =
      std::clamp(field.mean_item_x() + o.reach_beyond_items - kRootX, 0.05, blade.max_extension);
  r.z_low = pod.lip_height + blade.height / 2 + 0.01;  // just above the lip
  return r;
}

/// The widest free gap of rule 1 and what bounds it.
struct DirectGap {
  Candidate centre;
  int widest = 0;         // its width in 1 cm scan positions
  double lo = 0, hi = 0;  // y of its ends
  bool item_lo = false;   // its low end met an item, not the scan's bound
  bool item_hi = false;   // its high end did
};

/// Rule 1: the widest free gap for a straight vertical insertion: on a 1 cm
/// lateral scan at heights from just above the lip up to the top in 3 cm
/// steps, the longest run of positions with cost below the threshold; its
/// centre if the run is wide enough (the lowest such run wins ties).
DirectGap WidestDirectGap(const PodGeometry& pod, const validator::CostField& field,
                          const BladeSpec& blade, const Reach& r, const PolicyOptions& o) {
  DirectGap gap;
  const double z_high = pod.height - blade.height / 2 - 0.01;
  for (int level = 0; r.z_low + 0.03 * level <= z_high + 1e-9 || level < 3; ++level) {
    int run = 0;
    std::vector<Candidate> scan;
    for (double y = -r.w2 + o.direct_wall_clearance; y <= r.w2 - o.direct_wall_clearance + 1e-9;
         y += 0.01) {
      Candidate c{y, r.z_low + 0.03 * level, 0.0, r.target_extension};
      c.cost = CostAt(field, blade, c, validator::Strategy::kDirect);
      scan.push_back(c);
    }
    for (size_t i = 0; i < scan.size(); ++i) {
      run = scan[i].cost < o.direct_threshold_cm ? run + 1 : 0;
      if (run > gap.widest) {
        gap.widest = run;
        gap.centre = scan[i - run / 2];
        gap.lo = scan[i + 1 - run].y;
        gap.hi = scan[i].y;
        gap.item_lo = i + 1 - run > 0;
        gap.item_hi = i + 1 < scan.size();
      }
    }
  }
  return gap;
}

/// Rule 2: the low corners, 1.2 to 3 cm off a side wall, just above the lip
/// (LipSeek then lowers the blade onto it by force).
Candidate BestCorner(const validator::CostField& field, const BladeSpec& blade, const Reach& r) {
  Candidate corner;
  for (const double side : {1.0, -1.0}) {
    for (const double offset : {0.012, 0.02, 0.03}) {
      Candidate c{side * (r.w2 - offset), r.z_low, 0.0, r.target_extension};
      c.cost = CostAt(field, blade, c, validator::Strategy::kCorner);
      if (c.cost < corner.cost - 1e-12) corner = c;
    }
  }
  return corner;
}

/// One line of rule 3 at lateral y and height z: wall_backoff short of its
/// deepest clear entry, with that depth; with no clear entry, its shallowest
/// extension and depth -1.
std::pair<Candidate, double> WallLine(double y, double z, const validator::CostField& field,
                                      const BladeSpec& blade, const Reach& r,
                                      const PolicyOptions& o) {
  Candidate best_on_line;
  std::vector<Candidate> entries;  // the clear extensions, shallowest first
  for (double e = o.wall_min_extension; e <= r.target_extension + 1e-9; e += 0.01) {
    Candidate c{y, z, 0.0, e};
    c.cost = CostAt(field, blade, c, validator::Strategy::kWall);
    if (c.cost >= o.wall_threshold_cm) {
      if (entries.empty()) best_on_line = c;  // no clear entry: the shallowest
      break;
    }
    entries.push_back(c);
  }
  if (entries.empty()) return {best_on_line, -1};
  // wall_backoff short of the deepest clear entry (the 1 cm grid).
  const int back = static_cast<int>(std::lround(o.wall_backoff / 0.01));
  best_on_line = entries[std::max(0, static_cast<int>(entries.size()) - 1 - back)];
  return {best_on_line, entries.back().extension};
}

/// Rule 3: along a side wall, just outside the Wall variant's 5 cm margin:
/// the line the blade enters deepest before it meets an item (cost below
/// wall_threshold_cm; the WallSeek there is the critical pose, FollowWall and
/// the force-limited ExtendBlade then go on past the items), the lowest cost
/// on ties; a line with no clear entry counts by its cost at the shallowest
/// extension.
Candidate BestWallLine(const validator::CostField& field, const BladeSpec& blade, const Reach& r,
                       const PolicyOptions& o) {
  Candidate wall;
  double wall_depth = -1;
  for (const double side : {1.0, -1.0}) {
    for (const double offset : {o.wall_offset, o.wall_offset + 0.01, o.wall_offset + 0.02}) {
      for (int level = 1; level <= 3; ++level) {
        const auto [best_on_line, depth] =
            WallLine(side * (r.w2 - offset), r.z_low + 0.03 * level, field, blade, r, o);
        if (depth > wall_depth + 1e-9 ||
            (std::abs(depth - wall_depth) <= 1e-9 && best_on_line.cost < wall.cost - 1e-12)) {
          wall = best_on_line;
          wall_depth = depth;
        }
      }
    }
  }
  return wall;
}

/// The Direct critical pose: the gap's centre moved direct_lean towards the
/// item that bounds the run (of two, the nearer; the lower end on a tie); a
/// run that only the scan's bounds end stays centred.
Candidate LeanTowardsItem(const DirectGap& gap, const PolicyOptions& o) {
  Candidate chosen = gap.centre;
  const double to_lo = gap.centre.y - gap.lo, to_hi = gap.hi - gap.centre.y;
  if (gap.item_hi && (!gap.item_lo || to_hi < to_lo - 1e-9)) {
    chosen.y = std::min(gap.centre.y + o.direct_lean, gap.hi);
  } else if (gap.item_lo) {
    chosen.y = std::max(gap.centre.y - o.direct_lean, gap.lo);
  }
  return chosen;
}

/// The Corner critical pose: into the corner, towards the side wall, at most
/// until the plate touches the nominal wall, and down towards the lip, at most
/// onto it.
Candidate IntoCorner(const Candidate& corner, const PodGeometry& pod, const BladeSpec& blade,
                     const Reach& r, const PolicyOptions& o) {
  Candidate chosen = corner;
  const double limit = r.w2 - blade.thickness / 2;
  chosen.y = std::clamp(corner.y + (corner.y > 0 ? 1 : -1) * o.corner_approach, -limit, limit);
  chosen.z = std::max(corner.z - o.corner_approach, pod.lip_height + blade.height / 2);
  return chosen;
}

/// Execution noise on the critical pose.
Candidate WithExecutionNoise(const Candidate& chosen, const BladeSpec& blade, Rng& rng,
                             const PolicyOptions& o) {
  Candidate executed = chosen;
  executed.y += rng.Normal(0, o.noise_lateral);
  executed.z += rng.Normal(0, o.noise_height);
  executed.roll += rng.Normal(0, o.noise_roll_deg * M_PI / 180.0);
  executed.extension =
      std::clamp(executed.extension + rng.Normal(0, o.noise_extension), 0.0, blade.max_extension);
  return executed;
}

}  // namespace

OptionChecks CheckPolicyOptions(const PolicyOptions& o) {
  // Every comparison is written so that NaN fails it.
  OptionChecks checks;
  const std::pair<const char*, double> non_negative[] = {
      {"direct_threshold_cm", o.direct_threshold_cm},
      {"corner_threshold_cm", o.corner_threshold_cm},
      {"wall_threshold_cm", o.wall_threshold_cm},
      {"noise_lateral", o.noise_lateral},
      {"noise_height", o.noise_height},
      {"noise_roll_deg", o.noise_roll_deg},
      {"noise_extension", o.noise_extension},
      {"direct_lean", o.direct_lean},
      {"corner_approach", o.corner_approach},
      {"wall_backoff", o.wall_backoff}};
  for (const auto& [name, value] : non_negative) {
    checks.Require(value >= 0 && std::isfinite(value), name, value, "must be finite and >= 0");
  }
  checks.Require(std::isfinite(o.reach_beyond_items), "reach_beyond_items", o.reach_beyond_items,
                 "must be finite");
  checks.Require(o.wall_min_extension > 0 && std::isfinite(o.wall_min_extension),
                 "wall_min_extension", o.wall_min_extension, "must be finite and > 0");
  checks.InRange("direct_wall_clearance", o.direct_wall_clearance, 0.0, 0.1);
  checks.InRange("wall_offset", o.wall_offset, 0.01, 0.15);
  checks.Require(o.direct_gap > 0 && std::isfinite(o.direct_gap), "direct_gap", o.direct_gap,
                 "must be finite and > 0");
  return checks;
}

PolicyOptions PolicyOptionsFor(const std::map<std::string, double>& overrides,
                               const std::string& context) {
  PolicyOptions o;
  const std::map<std::string, double*> fields = {
      {"direct_threshold_cm", &o.direct_threshold_cm},
      {"direct_gap", &o.direct_gap},
      {"direct_wall_clearance", &o.direct_wall_clearance},
      {"corner_threshold_cm", &o.corner_threshold_cm},
      {"wall_threshold_cm", &o.wall_threshold_cm},
      {"wall_min_extension", &o.wall_min_extension},
      {"reach_beyond_items", &o.reach_beyond_items},
      {"noise_lateral", &o.noise_lateral},
      {"noise_height", &o.noise_height},
      {"noise_roll_deg", &o.noise_roll_deg},
      {"noise_extension", &o.noise_extension},
      {"direct_lean", &o.direct_lean},
      {"corner_approach", &o.corner_approach},
      {"wall_backoff", &o.wall_backoff},
      {"wall_offset", &o.wall_offset}};
  for (const auto& [name, value] : overrides) {
    const auto it = fields.find(name);
    if (it == fields.end()) {
      std::ostringstream text;
      text << value;
      ThrowInputError(context, "policy." + name, text.str(), "is not a policy field");
    }
    *it->second = value;
  }
  OptionChecks checks;
  checks.Include("policy", CheckPolicyOptions(o));
  checks.ThrowInputErrorIfAny(context);
  return o;
}

ProductionLabel RunProductionPolicy(const sim::Scene& scene, const validator::CostField& field,
                                    const BladeSpec& blade, Rng& rng, const PolicyOptions& o) {
  CheckPolicyOptions(o).ThrowInvalidArgumentIfAny("PolicyOptions");
  const PodGeometry& pod = scene.pod;
  const Reach reach = ReachOf(pod, field, blade, o);
  const DirectGap gap = WidestDirectGap(pod, field, blade, reach, o);
  const Candidate corner = BestCorner(field, blade, reach);
  const Candidate wall = BestWallLine(field, blade, reach, o);

  ProductionLabel label;
  Candidate chosen;
  if (gap.widest * 0.01 >= o.direct_gap - 1e-9) {
    label.strategy = validator::Strategy::kDirect;
    chosen = LeanTowardsItem(gap, o);
  } else if (corner.cost < o.corner_threshold_cm) {
    label.strategy = validator::Strategy::kCorner;
    chosen = IntoCorner(corner, pod, blade, reach, o);
  } else {
    label.strategy = validator::Strategy::kWall;
    chosen = wall;
  }

  const Candidate executed = WithExecutionNoise(chosen, blade, rng, o);
  validator::TrajectoryOptions trajectory;
  trajectory.reach_beyond_items = o.reach_beyond_items;
  label.trajectory =
      validator::ExpandTrajectory(label.strategy, Placement(executed), field, pod, blade,
                                  "production policy", trajectory, &label.critical_step);
  label.cost =
      EvaluateCost(field, blade, label.trajectory[label.critical_step].placement, label.strategy)
          .total;
  return label;
}

}  // namespace stowsim::generator
