#pragma once
/// @file The true affordance set: every blade placement on a dense grid whose
/// static cost C_total is below 1.0 against the true meshes.
///
/// Grid (per strategy, see StrategyDomain): lateral position y and height z in
/// 1 cm steps, roll about the insertion axis in 10 degree steps over
/// [-90, 90) degrees (the plate is symmetric under a half turn), extension in
/// 1 cm steps from 1 cm to the blade's maximum; root at kRootX.
///
/// Pruning, exact by construction (tested against brute force): each of the
/// plate's three sample profiles is a ray along +x; it is marched sample by
/// sample (5 mm, shared by every extension on the 1 cm grid), skipping samples
/// that the SDFs' 1-Lipschitz bound proves are farther than every margin, and
/// stopped once its own collision cost reaches 1.0 (collision cost never falls
/// as the blade extends). The line's cost for extension b is then
/// sum_e max over profiles of ReLU(m_e - phi_e) + C_reach(b).

#include <vector>

#include "core/blade.h"
#include "core/option_checks.h"
#include "io/episode.h"
#include "validator/static_cost.h"

namespace stowsim::generator {

/// The placements a strategy may use in a pod of the given interior size.
struct StrategyDomain {
  double y_min = 0, y_max = 0;  ///< lateral band(s): |y| in [y_min, y_max] when `mirrored`
  bool mirrored = false;        ///< the band exists against both side walls
  double z_min = 0, z_max = 0;
  double roll_min_deg = -90, roll_max_deg = 80;  ///< inclusive, 10 degree steps
};
StrategyDomain DomainOf(validator::Strategy strategy, double pod_width, double pod_height);

struct AffordanceOptions {
  double lateral_step = 0.01;
  double height_step = 0.01;
  double roll_step_deg = 10.0;
  double extension_step = 0.01;
  double sample_spacing = 0.005;  ///< must divide extension_step
  double dbscan_eps = 0.03;
  int dbscan_min_points = 5;
};

/// The rules the fields of `options` break (NaN fails every rule), e.g.
/// "lateral_step = 0, must be > 0"; none for valid options. The enumeration
/// and labelling functions below throw std::invalid_argument
/// "AffordanceOptions: <the first>".
OptionChecks CheckAffordanceOptions(const AffordanceOptions& options);

/// The valid lines of every strategy, with DBSCAN mode labels on the tip
/// positions (all strategies together). Deterministic; ordered by strategy,
/// then y, z, roll.
std::vector<io::Affordance> EnumerateAffordances(const validator::CostField& field,
                                                 const BladeSpec& blade, double pod_width,
                                                 double pod_height,
                                                 const AffordanceOptions& options = {});

/// Reference: the same set by evaluating validator::EvaluateCost on every
/// placement of the grid, restricted to `strategies` (slow; for tests).
std::vector<io::Affordance> EnumerateAffordancesBruteForce(
    const validator::CostField& field, const BladeSpec& blade, double pod_width, double pod_height,
    const std::vector<validator::Strategy>& strategies, const AffordanceOptions& options = {});

/// Applies DBSCAN to the tips of `affordances` and writes their mode labels;
/// returns the number of modes.
int LabelModes(std::vector<io::Affordance>* affordances, const AffordanceOptions& options = {});

/// The blade placement of an affordance line: StraightPlacement(kRootX, y, z,
/// roll, extension).
BladePlacement PlacementOf(const io::Affordance& line);

/// Indices of the lines of `strategy` in `affordances`, lowest cost first
/// (ties: lower index first). The first is the Oracle's top-1 (eval/).
std::vector<int> LinesByCost(const std::vector<io::Affordance>& affordances,
                             validator::Strategy strategy);

}  // namespace stowsim::generator
