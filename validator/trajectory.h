#pragma once
/// @file The one trajectory builder: a strategy's motion primitives around a
/// critical blade placement (DESIGN.md §4). The production policy
/// (generator/production_policy.h) and the replay of any prediction
/// (`stowsim replay --pred`, `stowsim evaluate`) both call ExpandTrajectory, so
/// a critical pose gives the same trajectory wherever it comes from.
///
/// Bin frame B, SI units. Everything after the critical pose is force-feedback
/// motion: the stored placements of those steps are targets the replay
/// executes under force control (validator/replay.h, docs/replay.md), not
/// positions it must reach.

#include <string>
#include <vector>

#include "core/blade.h"
#include "core/enum_names.h"
#include "core/pod_geometry.h"
#include "validator/static_cost.h"

namespace stowsim::validator {

/// The motion primitives of DESIGN.md §4.
enum class Primitive { kApproach, kExtendBlade, kWallSeek, kLipSeek, kFollowWall, kItemPush };
/// Their on-disk names (docs/dataset.md): Name(p), Parse<Primitive> (core/enum_names.h).
inline constexpr EnumName<Primitive> kPrimitiveNames[] = {
    {Primitive::kApproach, "Approach"},     {Primitive::kExtendBlade, "ExtendBlade"},
    {Primitive::kWallSeek, "WallSeek"},     {Primitive::kLipSeek, "LipSeek"},
    {Primitive::kFollowWall, "FollowWall"}, {Primitive::kItemPush, "ItemPush"}};
constexpr const auto& EnumNames(Primitive) { return kPrimitiveNames; }

/// One primitive and the blade placement it drives to.
struct TrajectoryStep {
  Primitive primitive = Primitive::kApproach;
  BladePlacement placement;
};

/// Throws InputError "<context>: <field> = <value>, <rule>" for a NaN or
/// infinite number, a rotation that is not orthonormal (a non-unit quaternion)
/// or a negative extension. `context` names the episode ("episode 12").
void CheckPlacement(const BladePlacement& placement, const std::string& context);

/// How a trajectory is laid out around its critical pose.
struct TrajectoryOptions {
  double approach_offset = 0.05;      ///< m: Approach root this far in front of the critical root
  double reach_beyond_items = 0.03;   ///< m: Wall's last ExtendBlade aims this far past the items
  double item_push_extension = 0.06;  ///< m: ItemPush depth (Wall)
};

/// The strategy's full trajectory around `critical` (DESIGN.md §4):
///  - every strategy starts with Approach: `approach_offset` in front of the
///    critical root (along B's x), blade retracted;
///  - Direct: ExtendBlade to the critical pose (critical step 1);
///  - Corner: ExtendBlade to the critical pose (critical step 1), WallSeek to
///    the nearer side wall, LipSeek down onto the lip;
///  - Wall: ItemPush `item_push_extension` deep when an item sits in the first
///    centimetres of the Wall band (the static cost of that shallow placement
///    under Wall is > 0 in `field`), WallSeek to the critical pose (the
///    critical step), FollowWall to the nearer side wall, ExtendBlade as deep
///    as the items need: the tip `reach_beyond_items` past the field's mean
///    item depth, at least the critical extension, at most the stroke.
/// `field` is the scene's cost field (the true meshes for a replay). Checks
/// the placement first (CheckPlacement with `context`). `critical_step`, when
/// given, receives the index of the critical pose.
std::vector<TrajectoryStep> ExpandTrajectory(Strategy strategy, const BladePlacement& critical,
                                             const CostField& field, const PodGeometry& pod,
                                             const BladeSpec& blade, const std::string& context,
                                             const TrajectoryOptions& options = {},
                                             int* critical_step = nullptr);

}  // namespace stowsim::validator
