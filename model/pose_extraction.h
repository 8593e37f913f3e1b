#pragma once
/// @file Occupancy -> blade poses (paper §3.3, DESIGN.md §5).
///
/// Input: the predicted blade occupancy Ô (kVoxelCount probabilities in
/// VoxelIndex order, core/voxel_grid.h) in the bin frame B. Steps:
///  1. threshold at tau (0.5): voxels with Ô >= tau are "on"; if none is, the
///     threshold is lowered to 0.5 * max Ô so a scene always gets poses;
///  2. 3D connected components of the "on" voxels with 26-connectivity (a rolled
///     plate less than one voxel thick touches its neighbours through edges and
///     corners, so 6-connectivity would break it apart);
///  3. per component, a straight placement (core StraightPlacement: blade along
///     +x of B): root x = kRootX (core/blade.h, -0.02 m), root y
///     and z = the mean of the component's voxel centres, extension
///     b = (x_max + 0.5) * voxel - kRootX with x_max the component's deepest
///     full voxel layer (the tip at the centre of that layer). "Full": holding
///     at least kTipLayerFraction (1/4) of the median cross-section of the
///     component's occupied layers. A plate's cross-section is the same in
///     every layer, so for a clean plate this is its deepest layer (the
///     paper's "component extent along the insertion axis"); what it trims is
///     a thin tail of stray voxels past the tip, the network's typical error,
///     which would otherwise lengthen the blade by a voxel per stray layer;
///  4. 18 rolls at 20° steps about the insertion axis, score
///     s = Σ_v Ô(v) · 1[B(P, b) ∩ v ≠ ∅] over the whole grid. A roll θ and
///     θ + 180° give the same plate (the plate is symmetric), so the 18 rolls
///     are 9 distinct plates: we score the 9 rolls in [0°, 180°) once each.
///  Top K: the (component, roll) placements ranked by score. Candidates (for the
///  multi-modality metrics): the same list, and while it has fewer than the
///  requested count, more placements rooted at the (y, z) centre of every voxel
///  column of every component, 9 rolls each, ranked by score and appended
///  (duplicates skipped).
///
/// The plate-voxel rule is the one of perception VoxelizeBlade (core
/// PlateIntersectsBox): a voxel is hit when its box intersects the plate. For a
/// straight placement the plate is a prism along x, so a hit is "x ranges
/// overlap and the voxel's y-z square meets the rolled t x h rectangle"; scores
/// use per-column prefix sums of Ô along x, which makes extraction O(components
/// x rolls x footprint cells).

#include <cstdint>
#include <vector>

#include "core/blade.h"
#include "core/voxel_grid.h"

namespace stowsim::model {

/// A component's x layer counts towards its extent when it holds at least this
/// fraction of the median cross-section of its occupied layers (step 3 above).
constexpr double kTipLayerFraction = 0.25;

struct ExtractionOptions {
  double threshold = 0.5;
  int rolls = 18;  ///< over 360°; must be even (pairs are the same plate)
  int k = 5;
  int candidates = 100;
};

struct ScoredPlacement {
  BladePlacement placement;
  double score = 0;
  int component = -1;  ///< index into ExtractedPoses::components
  double roll = 0;     ///< rad, in [0, pi)
};

struct ExtractedPoses {
  std::vector<ScoredPlacement> top_k;       ///< best first, size <= k
  std::vector<ScoredPlacement> candidates;  ///< best first, size <= candidates
  int components = 0;
};

/// The 26-connected components of the voxels with value >= threshold: one
/// label per voxel (-1 = off), labels 0..n-1 in order of first voxel in
/// VoxelIndex order. Returns n.
int LabelComponents(const std::vector<float>& occupancy, double threshold,
                    std::vector<int>* labels);

/// The voxels hit by a straight plate (x of the blade along +x of B) as flat
/// VoxelIndex values, by the rule above. Asserts the placement is straight.
std::vector<int> StraightPlateFootprint(const BladeSpec& spec, const BladePlacement& placement);

/// Extracts poses from Ô. Throws std::invalid_argument if occupancy does not
/// hold kVoxelCount values or the options are out of range.
ExtractedPoses ExtractPoses(const std::vector<float>& occupancy, const BladeSpec& spec,
                            const ExtractionOptions& options = {});

}  // namespace stowsim::model
