#pragma once
/// @file The paper's static cost metric (DESIGN.md §6): C_total = C_collision + C_reach.
///
/// Frames: everything in the bin frame B. SDFs and margins are in metres inside
/// the code; the reported costs are in centimetres (DESIGN.md §6, "Units").
///
///   phi_e       = min over blade samples of SDF_e (m); SDF < 0 inside a solid
///                 (for a wall: beyond its surface, outside the bin interior)
///   C_collision = sum_e w_e * ReLU(m_e - phi_e)      (in cm; m_e = 1 cm, w_e = 1;
///                                                    Wall strategy: left/right m_e = 5 cm)
///   C_reach     = ReLU(mean item-centroid x - x_tip)  (in cm; omitted for Wall)
///   valid       = C_total < 1.0;  violation = some phi_e < -m_e
///
/// Elements: the five wall faces (left, right, top, bottom, back; the lip is part
/// of the bottom element's solid) and each item.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/blade.h"
#include "core/enum_names.h"
#include "core/geometry.h"
#include "core/pod_geometry.h"

namespace stowsim::validator {

enum class Strategy { kDirect = 0, kCorner = 1, kWall = 2 };
constexpr int kNumStrategies = 3;
/// Their names (the shards' and reports' spelling): Name(s) (core/enum_names.h).
/// The command line and Python take them in any case: Parse<Strategy>(text,
/// file, field, NameCase::kAny) ("…, must be one of direct, corner, wall").
inline constexpr EnumName<Strategy> kStrategyNames[] = {
    {Strategy::kDirect, "Direct"}, {Strategy::kCorner, "Corner"}, {Strategy::kWall, "Wall"}};
constexpr const auto& EnumNames(Strategy) { return kStrategyNames; }
/// LowerName(s) gives "direct", "corner", "wall" (the Python package's spelling).

/// The geometry the metric is evaluated against: true meshes from the simulator
/// or meshes reconstructed from one view (generator::CostGeometryFromPerception).
/// Bin frame B.
struct CostGeometry {
  /// Wall surfaces in order left, right, top, bottom, back (as WallFace):
  /// open surfaces whose triangles face into the bin; the solid is beyond them.
  std::array<TriangleMesh, kNumWallFaces> walls;
  /// The lip band (closed mesh), merged into the bottom element's solid.
  TriangleMesh lip;
  /// Closed item meshes (outward-facing triangles). Need not be convex.
  std::vector<TriangleMesh> items;
  /// Interior box of the nominal pod, for bounding the SDF grids.
  double width = 0.26, height = 0.25, depth = 0.28;
};

struct ElementCost {
  std::string name;   ///< "left", ..., "back", "item 0", ...
  double phi = 0;     ///< min SDF over the blade samples (m)
  double margin = 0;  ///< m_e (m)
  double cost = 0;    ///< w_e * ReLU(m_e - phi_e), in cm
  bool violation = false;
};

struct CostBreakdown {
  double total = 0, collision = 0, reach = 0;  ///< cm
  bool valid = false;                          ///< total < 1.0
  bool violation = false;                      ///< some phi_e < -m_e
  double tip_x = 0;                            ///< m
  double mean_item_x = 0;                      ///< m
  std::vector<ElementCost> elements;
};

/// Human-readable multi-line table of a breakdown (for `stowsim cost`).
std::string FormatBreakdown(const CostBreakdown& breakdown, Strategy strategy);

/// Signed-distance fields of every element, precomputed so that queries are
/// fast (>= 5 million element queries per second per core is the target).
class CostField {
 public:
  /// Elements 0 .. kNumWalls - 1 are the wall faces (WallFace order), then the items.
  static constexpr int kNumWalls = kNumWallFaces;

  explicit CostField(const CostGeometry& geometry);
  /// With the items' SDFs exact only within `item_band` (m) of their surfaces
  /// instead of kExactBand (walls keep kExactBand: the Wall variant's side
  /// margin is 5 cm). EvaluateCost's costs and violations need item distances
  /// only below the items' 1 cm margin, so any item_band >= 0.01 gives them as
  /// the full band does (to the 1 mm contract), and a smaller band samples far
  /// fewer nodes: for callers that only evaluate costs (the production
  /// policy's scans). Sdf, SdfAll and FormatBreakdown then report an item
  /// farther than item_band as at least item_band. Throws std::invalid_argument
  /// for an item_band below 0.01 or above kExactBand.
  CostField(const CostGeometry& geometry, double item_band);
  /// As above with the items' grid spacing `item_spacing` and the walls'
  /// `wall_spacing` (m) instead of 8 and 12 mm: the same accuracy (cells that
  /// interpolate worse than 0.2 mm are answered by exact mesh queries), fewer
  /// nodes to build and more exact queries. Throws std::invalid_argument for
  /// a spacing outside [0.004, 0.032].
  CostField(const CostGeometry& geometry, double item_band, double item_spacing,
            double wall_spacing);
  ~CostField();
  CostField(CostField&&) noexcept;
  CostField& operator=(CostField&&) noexcept;

  int num_elements() const;  ///< kNumWalls walls + items
  std::string ElementName(int e) const;
  /// Mean item-centroid x (m); 0 without items.
  double mean_item_x() const;

  /// SDF of element e at p_B (m). Exact to <= 1 mm where |SDF| < `exact_band`
  /// (0.06 m); farther away the value is a lower bound that is >= exact_band
  /// outside a solid (so every margin's ReLU is 0 there).
  double Sdf(int e, const Eigen::Vector3d& p_B) const;
  /// Sdf(e, p_B) where that is below `threshold`; otherwise some value in
  /// [threshold, Sdf(e, p_B)], which may spare an exact mesh query. For
  /// callers that only need to know that an element is clear of `threshold`
  /// (a margin) and a lower bound on how far.
  double SdfOrBound(int e, const Eigen::Vector3d& p_B, double threshold) const;
  /// All elements at once into phi[0 .. num_elements()-1], skipping (writing
  /// +exact_band for) elements whose bounds are farther than exact_band.
  void SdfAll(const Eigen::Vector3d& p_B, double* phi) const;

  static constexpr double kExactBand = 0.06;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Margins (m) of element e under a strategy.
double ElementMargin(int e, Strategy strategy);

/// The full breakdown of one placement (samples every <= 5 mm along the three profiles).
CostBreakdown EvaluateCost(const CostField& field, const BladeSpec& blade,
                           const BladePlacement& placement, Strategy strategy);

/// EvaluateCost(...).total, bit for bit, from bounded queries: an element's
/// distance is only resolved where it is below both its margin and its
/// smallest distance so far (CostField::SdfOrBound), which is all the total
/// needs. For callers that compare many placements (the production policy).
double CostTotal(const CostField& field, const BladeSpec& blade, const BladePlacement& placement,
                 Strategy strategy);

}  // namespace stowsim::validator
