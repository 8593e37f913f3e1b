#include "generator/production_policy.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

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
              Strategy s) {
  return EvaluateCost(field, blade, Placement(c), s).total;
}

}  // namespace

std::string ValidatePolicyOptions(const PolicyOptions& o) {
  // Every comparison is written so that NaN fails it.
  const std::pair<const char*, double> non_negative[] = {
      {"direct_threshold_cm", o.direct_threshold_cm},
      {"corner_threshold_cm", o.corner_threshold_cm},
      {"noise_lateral", o.noise_lateral},
      {"noise_height", o.noise_height},
      {"noise_roll_deg", o.noise_roll_deg},
      {"noise_extension", o.noise_extension}};
  for (const auto& [name, value] : non_negative) {
    if (!(value >= 0) || !std::isfinite(value)) {
      std::ostringstream out;
      out << name << " = " << value << ", must be finite and >= 0";
      return out.str();
    }
  }
  if (!std::isfinite(o.reach_beyond_items)) {
    std::ostringstream out;
    out << "reach_beyond_items = " << o.reach_beyond_items << ", must be finite";
    return out.str();
  }
  if (!(o.direct_gap > 0) || !std::isfinite(o.direct_gap)) {
    std::ostringstream out;
    out << "direct_gap = " << o.direct_gap << ", must be finite and > 0";
    return out.str();
  }
  return "";
}

ProductionLabel RunProductionPolicy(const sim::Scene& scene, const validator::CostField& field,
                                    const BladeSpec& blade, Rng& rng, const PolicyOptions& o) {
  if (const std::string error = ValidatePolicyOptions(o); !error.empty()) {
    throw std::invalid_argument("PolicyOptions: " + error);
  }
  const PodGeometry& pod = scene.pod;
  const double w2 = pod.width / 2;
  const double target_extension =
      std::clamp(field.mean_item_x() + o.reach_beyond_items - kRootX, 0.05, blade.max_extension);
  const double z_low = pod.lip_height + blade.height / 2 + 0.01;  // just above the lip

  // Rule 1: the widest free gap for a straight vertical insertion: on a 1 cm
  // lateral scan at three heights, the longest run of positions with cost
  // below the threshold; its centre if the run is wide enough.
  Candidate direct;
  int widest = 0;
  for (int level = 0; level < 3; ++level) {
    int run = 0;
    std::vector<Candidate> scan;
    for (double y = -w2 + 0.02; y <= w2 - 0.02 + 1e-9; y += 0.01) {
      Candidate c{y, z_low + 0.03 * level, 0.0, target_extension};
      c.cost = CostAt(field, blade, c, Strategy::kDirect);
      scan.push_back(c);
    }
    for (size_t i = 0; i < scan.size(); ++i) {
      run = scan[i].cost < o.direct_threshold_cm ? run + 1 : 0;
      if (run > widest) {
        widest = run;
        direct = scan[i - run / 2];
      }
    }
  }
  // Rule 2: the low corners, 1.2 to 3 cm off a side wall, just above the lip
  // (LipSeek then lowers the blade onto it by force).
  Candidate corner;
  for (const double side : {1.0, -1.0}) {
    for (const double offset : {0.012, 0.02, 0.03}) {
      Candidate c{side * (w2 - offset), z_low, 0.0, target_extension};
      c.cost = CostAt(field, blade, c, Strategy::kCorner);
      if (c.cost < corner.cost - 1e-12) corner = c;
    }
  }
  // Rule 3: along a side wall, just outside the Wall variant's 5 cm margin.
  Candidate wall;
  for (const double side : {1.0, -1.0}) {
    for (const double offset : {0.055, 0.065, 0.075}) {
      for (int level = 1; level <= 3; ++level) {
        Candidate c{side * (w2 - offset), z_low + 0.03 * level, 0.0, target_extension};
        c.cost = CostAt(field, blade, c, Strategy::kWall);
        if (c.cost < wall.cost - 1e-12) wall = c;
      }
    }
  }

  ProductionLabel label;
  Candidate chosen;
  if (widest * 0.01 >= o.direct_gap - 1e-9) {
    label.strategy = Strategy::kDirect;
    chosen = direct;
  } else if (corner.cost < o.corner_threshold_cm) {
    label.strategy = Strategy::kCorner;
    chosen = corner;
  } else {
    label.strategy = Strategy::kWall;
    chosen = wall;
  }

  // Execution noise on the critical pose.
  Candidate executed = chosen;
  executed.y += rng.Normal(0, o.noise_lateral);
  executed.z += rng.Normal(0, o.noise_height);
  executed.roll += rng.Normal(0, o.noise_roll_deg * M_PI / 180.0);
  executed.extension =
      std::clamp(executed.extension + rng.Normal(0, o.noise_extension), 0.0, blade.max_extension);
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
