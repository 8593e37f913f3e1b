// How the SDFs are computed (details in validator/internal/):
//  - mesh_distance: exact point-to-triangle distances over a BVH, sign from
//    angle-weighted pseudonormals (winding number at mesh defects), so items
//    may be non-convex. Bullet's GJK/EPA point distance was measured as the
//    alternative (bench/validator_bench.cc: ~3x slower per query than the
//    sampled field, and exact only for convex shapes).
//  - sampled_sdf: per-element grids (8 mm nodes for items and the lip over
//    their bounds grown by kExactBand, 12 mm for walls), trilinear where the
//    corners show that to be accurate to 0.2 mm, exact queries in the other
//    cells; the measured error within the band is <= 0.17 mm (contract 1 mm).
//  - element_field: walls extended beyond their rim by their edge plane, the
//    bottom's solid the union of floor and lip, values clamped to kExactBand.
#include "validator/static_cost.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <utility>

#include "sim/pod.h"
#include "validator/internal/element_field.h"

namespace stowsim::validator {
namespace {

constexpr double kCmPerM = 100.0;
constexpr double kSampleSpacing = 0.005;  // DESIGN.md §6: <= 5 mm along each profile
constexpr double kDefaultMargin = 0.01;
constexpr double kWallSideMargin = 0.05;

/// Centroid of the solid bounded by a closed mesh (divergence theorem); the
/// vertex mean when the enclosed volume is (numerically) zero.
Eigen::Vector3d SolidCentroid(const TriangleMesh& mesh) {
  double six_volume = 0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
    const double v = a.dot(b.cross(c));
    six_volume += v;
    moment += v * (a + b + c);
  }
  const double extent = mesh.Bounds().sizes().maxCoeff();
  if (std::abs(six_volume) > 1e-9 * extent * extent * extent) return moment / (4 * six_volume);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : mesh.vertices) mean += v;
  return mesh.vertices.empty() ? mean : Eigen::Vector3d(mean / mesh.vertices.size());
}

}  // namespace

struct CostField::Impl {
  std::vector<internal::ElementField> elements;
  int num_items = 0;
  double mean_item_x = 0;
};

CostField::CostField(const CostGeometry& geometry) : CostField(geometry, kExactBand) {}

CostField::CostField(const CostGeometry& geometry, double item_band)
    : CostField(geometry, item_band, internal::kClosedSpacing, internal::kWallSpacing) {}

CostField::CostField(const CostGeometry& geometry, double item_band, double item_spacing,
                     double wall_spacing)
    : impl_(std::make_unique<Impl>()) {
  if (!(item_band >= kDefaultMargin && item_band <= kExactBand)) {
    throw std::invalid_argument("CostField: item_band = " + std::to_string(item_band) +
                                ", must be in [0.01, " + std::to_string(kExactBand) + "]");
  }
  for (const auto& [name, spacing] : {std::pair<const char*, double>{"item_spacing", item_spacing},
                                      {"wall_spacing", wall_spacing}}) {
    if (!(spacing >= 0.004 && spacing <= 0.032)) {
      throw std::invalid_argument(std::string("CostField: ") + name + " = " +
                                  std::to_string(spacing) + ", must be in [0.004, 0.032]");
    }
  }
  for (int f = 0; f < kNumWalls; ++f) {
    internal::ElementField element(kExactBand, internal::kClosedSpacing, wall_spacing);
    element.AddWall(geometry.walls[f]);
    if (f == static_cast<int>(WallFace::kBottom)) element.AddClosed(geometry.lip);
    impl_->elements.push_back(std::move(element));
  }
  double sum_x = 0;
  for (const TriangleMesh& item : geometry.items) {
    internal::ElementField element(item_band, item_spacing);
    element.AddClosed(item);
    impl_->elements.push_back(std::move(element));
    sum_x += SolidCentroid(item).x();
  }
  impl_->num_items = static_cast<int>(geometry.items.size());
  if (impl_->num_items > 0) impl_->mean_item_x = sum_x / impl_->num_items;
}

CostField::~CostField() = default;
CostField::CostField(CostField&&) noexcept = default;
CostField& CostField::operator=(CostField&&) noexcept = default;

int CostField::num_elements() const { return static_cast<int>(impl_->elements.size()); }

std::string CostField::ElementName(int e) const {
  if (e < kNumWalls) return Name(static_cast<WallFace>(e));
  return "item " + std::to_string(e - kNumWalls);
}

double CostField::mean_item_x() const { return impl_->mean_item_x; }

double CostField::Sdf(int e, const Eigen::Vector3d& p_B) const {
  return impl_->elements[e].Sdf(p_B);
}

double CostField::SdfOrBound(int e, const Eigen::Vector3d& p_B, double threshold) const {
  return impl_->elements[e].SdfOrBound(p_B, threshold);
}

void CostField::SdfAll(const Eigen::Vector3d& p_B, double* phi) const {
  const std::vector<internal::ElementField>& elements = impl_->elements;
  for (size_t e = 0; e < elements.size(); ++e) phi[e] = elements[e].Sdf(p_B);
}

double ElementMargin(int e, Strategy strategy) {
  const bool side_wall =
      e == static_cast<int>(WallFace::kLeft) || e == static_cast<int>(WallFace::kRight);
  return strategy == Strategy::kWall && side_wall ? kWallSideMargin : kDefaultMargin;
}

namespace {

/// The reach term (cm): the tip short of the mean item depth; none for Wall or
/// an empty pod.
double ReachCost(const CostField& field, const BladePlacement& placement, Strategy strategy) {
  if (strategy == Strategy::kWall || field.num_elements() <= CostField::kNumWalls) return 0;
  return kCmPerM * std::max(0.0, field.mean_item_x() - placement.TipInB().x());
}

}  // namespace

CostBreakdown EvaluateCost(const CostField& field, const BladeSpec& blade,
                           const BladePlacement& placement, Strategy strategy) {
  const int num = field.num_elements();
  std::vector<double> phi(num, std::numeric_limits<double>::infinity()), at(num);
  for (const Eigen::Vector3d& p_B : BladeSamples(blade, placement, kSampleSpacing)) {
    field.SdfAll(p_B, at.data());
    for (int e = 0; e < num; ++e) phi[e] = std::min(phi[e], at[e]);
  }
  CostBreakdown out;
  out.tip_x = placement.TipInB().x();
  out.mean_item_x = field.mean_item_x();
  for (int e = 0; e < num; ++e) {
    ElementCost c;
    c.name = field.ElementName(e);
    c.phi = phi[e];
    c.margin = ElementMargin(e, strategy);
    c.cost = kCmPerM * std::max(0.0, c.margin - c.phi);  // w_e = 1
    c.violation = c.phi < -c.margin;
    out.collision += c.cost;
    out.violation = out.violation || c.violation;
    out.elements.push_back(std::move(c));
  }
  out.reach = ReachCost(field, placement, strategy);
  out.total = out.collision + out.reach;
  out.valid = out.total < 1.0;
  return out;
}

double CostTotal(const CostField& field, const BladeSpec& blade, const BladePlacement& placement,
                 Strategy strategy) {
  const int num = field.num_elements();
  std::vector<double> phi(num, std::numeric_limits<double>::infinity()), margin(num);
  for (int e = 0; e < num; ++e) margin[e] = ElementMargin(e, strategy);
  for (const Eigen::Vector3d& p_B : BladeSamples(blade, placement, kSampleSpacing)) {
    for (int e = 0; e < num; ++e) {
      // Below the threshold the value is exact; at or above it, it changes
      // neither the minimum (once below the margin) nor a zero cost.
      phi[e] = std::min(phi[e], field.SdfOrBound(e, p_B, std::min(margin[e], phi[e])));
    }
  }
  // Summed as EvaluateCost sums them, so the totals agree bit for bit.
  double collision = 0;
  for (int e = 0; e < num; ++e) collision += kCmPerM * std::max(0.0, margin[e] - phi[e]);
  return collision + ReachCost(field, placement, strategy);
}

std::string FormatBreakdown(const CostBreakdown& breakdown, Strategy strategy) {
  std::string out;
  char line[160];
  const auto add = [&](const char* format, auto... args) {
    std::snprintf(line, sizeof(line), format, args...);
    out += line;
  };
  add("static cost, strategy %s (costs in cm, lengths in mm)\n", Name(strategy));
  add("  %-10s %10s %10s %10s\n", "element", "phi", "margin", "cost");
  for (const ElementCost& e : breakdown.elements) {
    // Beyond the exact band the SDF is only a lower bound (static_cost.h).
    char phi[32];
    if (e.phi >= CostField::kExactBand) {
      std::snprintf(phi, sizeof(phi), ">= %.1f", 1000 * CostField::kExactBand);
    } else {
      std::snprintf(phi, sizeof(phi), "%.1f", 1000 * e.phi);
    }
    add("  %-10s %10s %10.1f %10.3f%s\n", e.name.c_str(), phi, 1000 * e.margin, e.cost,
        e.violation ? "  VIOLATION" : "");
  }
  add("  %-10s %32.3f\n", "collision", breakdown.collision);
  if (strategy == Strategy::kWall) {
    add("  %-10s %32s\n", "reach", "omitted");
  } else {
    add("  %-10s %32.3f  (mean item x %.1f mm, tip x %.1f mm)\n", "reach", breakdown.reach,
        1000 * breakdown.mean_item_x, 1000 * breakdown.tip_x);
  }
  add("  %-10s %32.3f\n", "total", breakdown.total);
  add("  verdict: %s (total %s 1.0), %s\n", breakdown.valid ? "valid" : "INVALID",
      breakdown.valid ? "<" : ">=",
      breakdown.violation ? "VIOLATION (penetration deeper than a margin)" : "no violation");
  return out;
}

}  // namespace stowsim::validator
