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
#include "core/option_checks.h"
#include "core/rng.h"
#include "io/episode.h"
#include "sim/scene.h"
#include "validator/static_cost.h"
#include "validator/trajectory.h"

namespace stowsim::generator {

/// Defaults calibrated on the default family against the paper's July cycles
/// with GCU <= 0.5 (docs/generating.md, Calibration; tools/calibration_probe
/// on tuning seeds): the policy planning on the reconstruction gave the mix
/// 51 / 33 / 16 % and executed C_total against the reconstruction 0.50 / 1.17 /
/// 0.97 cm (paper 0.56 / 1.17 / 1.18) on 160 scenes (data version 3). A scene family overrides
/// any field in its YAML's `policy:` section (PolicyOptionsFor).
struct PolicyOptions {
  double direct_threshold_cm = 1.2;  ///< cm: a lateral position counts as free below this
  double direct_gap = 0.08;          ///< m: Direct needs a free run at least this wide
  /// m: the Direct scan keeps this far off the side walls (a gap between items,
  /// not the corner)
  double direct_wall_clearance = 0.02;
  double corner_threshold_cm = 0.5;  ///< cm
  /// cm: Wall enters its line as deep as the cost stays below this (at least
  /// wall_min_extension)
  double wall_threshold_cm = 2.5;
  double wall_min_extension = 0.04;  ///< m
  double reach_beyond_items = 0.03;  ///< m past the mean item depth
  double noise_lateral = 0.005;      ///< m (standard deviation)
  double noise_height = 0.005;       ///< m
  double noise_roll_deg = 3.5;
  double noise_extension = 0.012;  ///< m
  /// m: the executed Direct pose sits this far from the centre of its free run
  /// towards the item that ends the run (of two, the nearer), at most to the
  /// run's end: production inserts beside the item it sweeps aside, not in
  /// the middle of the gap. A run that only the scan's bounds end stays centred
  double direct_lean = 0.05;
  /// m: the executed Corner pose sits this much closer to its side wall and
  /// this much lower than the checked line, into the corner that WallSeek and
  /// LipSeek then seek by force (the paper's "conservative wall-approaching
  /// behaviour"); at most until the plate touches the nominal wall and the lip
  double corner_approach = 0.006;
  /// m: the Wall entry (the critical WallSeek pose) stops this much short of
  /// the deepest extension below wall_threshold_cm, at least wall_min_extension
  double wall_backoff = 0.0;
  /// m: the nearest Wall line's plate centre lies this far inside a side
  /// wall's nominal plane, the other two 1 and 2 cm farther. Nearer than the
  /// Wall variant's 5 cm side margin (plus half the plate), the side wall
  /// itself costs
  double wall_offset = 0.045;
};

/// The rules the fields of `options` break (NaN fails every rule): thresholds
/// and noise deviations, direct_lean, corner_approach and wall_backoff finite
/// and >= 0, reach_beyond_items finite, wall_min_extension and direct_gap
/// finite and > 0, direct_wall_clearance in [0, 0.1], wall_offset in [0.01,
/// 0.15]; none for valid options. RunProductionPolicy throws
/// std::invalid_argument "PolicyOptions: <the first>".
OptionChecks CheckPolicyOptions(const PolicyOptions& options);

/// The defaults with a scene family's `policy:` overrides (sim::SceneConfig::policy)
/// applied. Throws InputError "<context>: policy.<field> = <value>, <rule>" for
/// an unknown field or the first value CheckPolicyOptions refuses.
PolicyOptions PolicyOptionsFor(const std::map<std::string, double>& overrides,
                               const std::string& context);

struct ProductionLabel {
  validator::Strategy strategy = validator::Strategy::kDirect;
  std::vector<validator::TrajectoryStep> trajectory;
  int critical_step = 0;
  double cost = 0;  ///< C_total of the executed critical pose (cm)
};

/// Deterministic for a given scene, field and rng state. `field` is what the
/// policy sees: generate passes the reconstruction of the episode's view
/// (docs/generating.md, "The production policy"), as a real production system
/// plans on its own reconstruction; tests may pass the true meshes.
ProductionLabel RunProductionPolicy(const sim::Scene& scene, const validator::CostField& field,
                                    const BladeSpec& blade, Rng& rng,
                                    const PolicyOptions& options = {});

}  // namespace stowsim::generator
