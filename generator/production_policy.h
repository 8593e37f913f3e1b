#pragma once
/// @file The production policy: plays the production stow system. For each scene
/// it picks ONE strategy and ONE executed trajectory by rules a stow engineer
/// would write, plus small seeded execution noise. Unimodal by construction.
///
/// Rules, in order (all measured on the scene with the static cost metric):
///  1. Direct when a straight, vertical blade just above the lip (or a little
///     higher) reaches past the items with cost below `direct_threshold_cm` over a
///     lateral run at least `direct_gap` wide (a free gap): the run's centre.
///  2. Corner when the low corner against a side wall is clear enough (cost
///     below `corner_threshold_cm`): the better side.
///  3. Wall otherwise: along the side wall with the lower Wall-variant cost,
///     pushing an item aside first when one blocks the approach.
/// The executed critical pose is the rule's pose plus Gaussian execution noise;
/// the trajectory around it is validator::ExpandTrajectory's, the same that
/// the replay of any prediction uses.

#include <map>
#include <string>

#include "core/blade.h"
#include "core/rng.h"
#include "generator/episode.h"
#include "sim/scene.h"
#include "validator/static_cost.h"
#include "validator/trajectory.h"

namespace stowsim::generator {

/// Defaults calibrated on the default family (tools/policy_probe, 100 scenes):
/// strategy mix 50 % Direct, 33 % Corner, 17 % Wall on seeds 0-99 and 60 / 22 /
/// 18 on seeds 7000-7099 (the paper's test set: 51 / 29 / 20), mean executed
/// C_total 0.40, 82-88 % valid. A scene family overrides any field in its
/// YAML's `policy:` section (PolicyOptionsFor).
struct PolicyOptions {
  double direct_threshold_cm = 0.3;  ///< cm: a lateral position counts as free below this
  double direct_gap = 0.06;          ///< m: Direct needs a free run at least this wide
  /// m: the Direct scan keeps this far off the side walls (a gap between items,
  /// not the corner)
  double direct_wall_clearance = 0.02;
  double corner_threshold_cm = 0.15;  ///< cm
  /// cm: Wall enters its line as deep as the cost stays below this (at least
  /// wall_min_extension)
  double wall_threshold_cm = 0.5;
  double wall_min_extension = 0.04;  ///< m
  double reach_beyond_items = 0.03;  ///< m past the mean item depth
  double noise_lateral = 0.007;      ///< m (standard deviation)
  double noise_height = 0.007;       ///< m
  double noise_roll_deg = 3.5;
  double noise_extension = 0.012;  ///< m
};

/// Checks every field of `options` (NaN fails every rule): thresholds and
/// noise deviations finite and >= 0, reach_beyond_items finite, direct_gap > 0. Returns "" when all
/// are valid, else
/// "<field> = <value>, <rule>" for the first bad one. RunProductionPolicy
/// throws std::invalid_argument with this message.
std::string ValidatePolicyOptions(const PolicyOptions& options);

/// The defaults with a scene family's `policy:` overrides (sim::SceneConfig::policy)
/// applied. Throws InputError "<context>: policy.<field> = <value>, <rule>" for
/// an unknown field or a value ValidatePolicyOptions refuses.
PolicyOptions PolicyOptionsFor(const std::map<std::string, double>& overrides,
                               const std::string& context);

struct ProductionLabel {
  Strategy strategy = Strategy::kDirect;
  std::vector<TrajectoryStep> trajectory;
  int critical_step = 0;
  double cost = 0;  ///< C_total of the executed critical pose (cm)
};

/// Deterministic for a given scene, field and rng state.
ProductionLabel RunProductionPolicy(const sim::Scene& scene, const validator::CostField& field,
                                    const BladeSpec& blade, Rng& rng,
                                    const PolicyOptions& options = {});

}  // namespace stowsim::generator
