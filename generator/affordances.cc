#include "generator/affordances.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>

#include "validator/dbscan.h"

namespace stowsim::generator {
namespace {

using validator::CostField;
using validator::ElementMargin;

constexpr double kDegToRad = M_PI / 180.0;
// Twice the largest deviation of CostField::Sdf from the exact distance (the
// field promises <= 1 mm; measured <= 0.2 mm): a skip stays exact with this
// much in reserve.
constexpr double kSdfTolerance = 0.002;

/// Grid values k * step (k integer) inside [lo, hi], ascending.
std::vector<double> GridValues(double lo, double hi, double step) {
  std::vector<double> out;
  const long k0 = static_cast<long>(std::ceil(lo / step - 1e-9));
  const long k1 = static_cast<long>(std::floor(hi / step + 1e-9));
  for (long k = k0; k <= k1; ++k) out.push_back(k * step);
  return out;
}

std::vector<double> LateralValues(const StrategyDomain& d, double step) {
  if (!d.mirrored) return GridValues(d.y_min, d.y_max, step);
  std::vector<double> out = GridValues(-d.y_max, -d.y_min, step);
  for (double y : GridValues(d.y_min, d.y_max, step)) out.push_back(y);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

int NumExtensions(const BladeSpec& blade, const AffordanceOptions& o) {
  return static_cast<int>(std::floor(blade.max_extension / o.extension_step + 1e-9));
}

/// Per-profile element costs (cm) for every extension index, sparse over elements.
struct ProfileCosts {
  std::vector<std::pair<int, std::vector<float>>> elements;
  int stop = std::numeric_limits<int>::max();  ///< first extension index whose own cost >= 1
};

/// Marches one profile: the ray from (kRootX, y, z) along +x, samples every
/// `spacing`, for extensions (k + 1) * extension_step, k = 0 .. K - 1.
///
/// Each element is evaluated only at the samples where it may be within its
/// margin: after a query at distance phi from it, the next
/// floor((phi - margin - kSdfTolerance) / spacing) samples are clear of it
/// (exact SDFs are 1-Lipschitz; the grids are within kSdfTolerance of exact,
/// so the bound keeps that much in reserve), and a sample where no element
/// is due is skipped. A skipped query would have added a zero ReLU, so the
/// costs are those of evaluating every element at every sample.
ProfileCosts MarchProfile(const CostField& field, const std::vector<double>& margins, double y,
                          double z, int K, const AffordanceOptions& o) {
  const int ratio = static_cast<int>(std::lround(o.extension_step / o.sample_spacing));
  const int last_sample = K * ratio;
  const int n = field.num_elements();
  std::vector<double> running(n, 0.0);  // max over samples so far of ReLU(m - phi), cm
  std::vector<int> slot(n, -1);
  std::vector<int> due(n, 0);  // the next sample at which each element is evaluated
  ProfileCosts out;
  int filled = 0;  // extension indices < filled are final
  const auto finalize_until = [&](int k_end) {
    for (; filled < std::min(k_end, K); ++filled) {
      for (auto& [e, costs] : out.elements) costs[filled] = static_cast<float>(running[e]);
    }
  };
  for (int i = 0; i <= last_sample;) {
    // Sample i first counts for extension index max(0, ceil(i / ratio) - 1).
    const int k_first = std::max(0, (i + ratio - 1) / ratio - 1);
    finalize_until(k_first);
    const Eigen::Vector3d p(kRootX + i * o.sample_spacing, y, z);
    double own = 0;
    int next = std::numeric_limits<int>::max();
    for (int e = 0; e < n; ++e) {
      if (due[e] <= i) {
        // Exact below the margin; above it a lower bound is all the skip needs.
        const double phi = field.SdfOrBound(e, p, margins[e]);
        if (phi < margins[e]) {
          const double c = (margins[e] - phi) * 100.0;
          if (slot[e] < 0) {
            slot[e] = static_cast<int>(out.elements.size());
            out.elements.emplace_back(e, std::vector<float>(K, 0.0f));
          }
          running[e] = std::max(running[e], c);
        }
        const double reach = phi - margins[e] - kSdfTolerance;
        const int skip = reach > 0 ? static_cast<int>(std::floor(reach / o.sample_spacing)) : 0;
        due[e] = i + 1 + skip;
      }
      own += running[e];
      next = std::min(next, due[e]);
    }
    if (own >= 1.0) {
      // Collision cost never decreases with extension: every longer one fails.
      out.stop = k_first;
      break;
    }
    i = next;
  }
  finalize_until(out.stop == std::numeric_limits<int>::max() ? K : out.stop);
  return out;
}

struct ProfileKey {
  long y, z;
  int margin_set;
  bool operator<(const ProfileKey& o) const {
    return std::tie(y, z, margin_set) < std::tie(o.y, o.z, o.margin_set);
  }
};

/// The best extension index of a line given C_total per extension index: the
/// lowest cost, ties (within 1e-9 cm, rounding) going to the longest extension;
/// and the valid run [lo, hi] around it. False when no extension is valid.
bool PickRun(const std::vector<double>& total, int* best, int* lo, int* hi) {
  double min_cost = std::numeric_limits<double>::infinity();
  for (double c : total) min_cost = std::min(min_cost, c);
  if (!(min_cost < 1.0)) return false;
  *best = -1;
  for (int k = 0; k < static_cast<int>(total.size()); ++k) {
    if (total[k] <= min_cost + 1e-9) *best = k;
  }
  *lo = *hi = *best;
  while (*lo > 0 && total[*lo - 1] < 1.0) --*lo;
  while (*hi + 1 < static_cast<int>(total.size()) && total[*hi + 1] < 1.0) ++*hi;
  return true;
}

void SetRun(const std::vector<double>& total, int best, int lo, int hi, const AffordanceOptions& o,
            io::Affordance* out) {
  out->extension = (best + 1) * o.extension_step;
  out->extension_min = (lo + 1) * o.extension_step;
  out->extension_max = (hi + 1) * o.extension_step;
  out->cost = total[best];
}

/// Buffers BestRun reuses from line to line.
struct LineScratch {
  std::vector<int> elements;                       ///< ascending, each once
  std::vector<std::array<const float*, 3>> costs;  ///< per element: its cost rows, or null
  std::vector<double> total;
};

/// Combines the three profiles of a line into the best valid run, if any.
/// An element's cost is its maximum over the profiles that see it; C_total sums
/// those in ascending element order.
bool BestRun(const std::array<const ProfileCosts*, 3>& profiles, validator::Strategy strategy,
             double mean_item_x, int K, const AffordanceOptions& o, LineScratch* scratch,
             io::Affordance* out) {
  int stop = K;
  for (const ProfileCosts* p : profiles) stop = std::min(stop, p->stop);
  std::vector<int>& elements = scratch->elements;
  elements.clear();
  for (const ProfileCosts* p : profiles) {
    for (const auto& [e, costs] : p->elements) elements.push_back(e);
  }
  std::sort(elements.begin(), elements.end());
  elements.erase(std::unique(elements.begin(), elements.end()), elements.end());
  scratch->costs.assign(elements.size(), {nullptr, nullptr, nullptr});
  for (int q = 0; q < 3; ++q) {
    for (const auto& [e, costs] : profiles[q]->elements) {
      const size_t at = std::lower_bound(elements.begin(), elements.end(), e) - elements.begin();
      scratch->costs[at][q] = costs.data();
    }
  }
  std::vector<double>& total = scratch->total;
  total.assign(K, std::numeric_limits<double>::infinity());
  for (int k = 0; k < stop; ++k) {
    double c = 0;
    for (const std::array<const float*, 3>& rows : scratch->costs) {
      float m = 0.0f;
      for (const float* row : rows) {
        if (row != nullptr) m = std::max(m, row[k]);
      }
      c += m;
    }
    if (strategy != validator::Strategy::kWall) {
      const double tip_x = kRootX + (k + 1) * o.extension_step;
      c += std::max(0.0, mean_item_x - tip_x) * 100.0;
    }
    total[k] = c;
  }
  int best, lo, hi;
  if (!PickRun(total, &best, &lo, &hi)) return false;
  out->strategy = strategy;
  SetRun(total, best, lo, hi, o, out);
  return true;
}

}  // namespace

StrategyDomain DomainOf(validator::Strategy strategy, double pod_width, double pod_height) {
  StrategyDomain d;
  const double w2 = pod_width / 2;
  switch (strategy) {
    case validator::Strategy::kDirect:
      d.y_min = -w2;
      d.y_max = w2;
      d.z_min = 0;
      d.z_max = pod_height;
      break;
    case validator::Strategy::kCorner:  // low, against a side wall, then seeks wall and lip
      d.mirrored = true;
      d.y_min = w2 - 0.06;
      d.y_max = w2;
      d.z_min = 0;
      d.z_max = 0.12;
      break;
    case validator::Strategy::kWall:  // clear of a side wall by its 5 cm margin, plate near
                                      // parallel to it
      d.mirrored = true;
      d.y_min = w2 - 0.12;
      d.y_max = w2 - 0.03;
      d.z_min = 0;
      d.z_max = pod_height;
      d.roll_min_deg = -30;
      d.roll_max_deg = 30;
      break;
  }
  return d;
}

namespace {

void CheckOptions(const AffordanceOptions& o) {
  CheckAffordanceOptions(o).ThrowInvalidArgumentIfAny("AffordanceOptions");
}

}  // namespace

OptionChecks CheckAffordanceOptions(const AffordanceOptions& o) {
  // Every comparison is written so that NaN fails it.
  OptionChecks checks;
  const std::pair<const char*, double> steps[] = {
      {"lateral_step", o.lateral_step},     {"height_step", o.height_step},
      {"roll_step_deg", o.roll_step_deg},   {"extension_step", o.extension_step},
      {"sample_spacing", o.sample_spacing}, {"dbscan_eps", o.dbscan_eps}};
  for (const auto& [name, value] : steps) {
    checks.Require(value > 0 && std::isfinite(value), name, value, "must be > 0");
  }
  const double ratio = std::round(o.extension_step / o.sample_spacing);
  if (!(ratio >= 1 &&
        std::abs(ratio * o.sample_spacing - o.extension_step) <= 1e-9 * o.extension_step)) {
    checks.Add("sample_spacing", o.sample_spacing,
               "must divide extension_step = " + NumberText(o.extension_step));
  }
  checks.AtLeast("dbscan_min_points", o.dbscan_min_points, 1);
  return checks;
}

std::vector<io::Affordance> EnumerateAffordances(const CostField& field, const BladeSpec& blade,
                                                 double pod_width, double pod_height,
                                                 const AffordanceOptions& o) {
  CheckOptions(o);
  const int K = NumExtensions(blade, o);
  const int n = field.num_elements();
  std::map<ProfileKey, ProfileCosts> cache;
  LineScratch scratch;
  std::vector<io::Affordance> out;
  for (int s = 0; s < validator::kNumStrategies; ++s) {
    const auto strategy = static_cast<validator::Strategy>(s);
    std::vector<double> margins(n);
    for (int e = 0; e < n; ++e) margins[e] = ElementMargin(e, strategy);
    const int margin_set = strategy == validator::Strategy::kWall ? 1 : 0;
    const StrategyDomain d = DomainOf(strategy, pod_width, pod_height);
    const auto profile = [&](double py, double pz) -> const ProfileCosts& {
      const ProfileKey key{std::lround(py * 1e6), std::lround(pz * 1e6), margin_set};
      auto it = cache.find(key);
      if (it == cache.end())
        it = cache.emplace(key, MarchProfile(field, margins, py, pz, K, o)).first;
      return it->second;
    };
    for (double y : LateralValues(d, o.lateral_step)) {
      for (double z : GridValues(d.z_min, d.z_max, o.height_step)) {
        for (double roll_deg : GridValues(d.roll_min_deg, d.roll_max_deg, o.roll_step_deg)) {
          const double roll = roll_deg * kDegToRad;
          // Profile z' = +h/2, 0, -h/2 in the blade frame, rolled about x.
          const double dy = -std::sin(roll) * blade.height / 2,
                       dz = std::cos(roll) * blade.height / 2;
          const std::array<const ProfileCosts*, 3> profiles = {
              &profile(y + dy, z + dz), &profile(y, z), &profile(y - dy, z - dz)};
          io::Affordance a;
          if (!BestRun(profiles, strategy, field.mean_item_x(), K, o, &scratch, &a)) continue;
          a.y = y;
          a.z = z;
          a.roll = roll;
          out.push_back(a);
        }
      }
    }
  }
  LabelModes(&out, o);
  return out;
}

std::vector<io::Affordance> EnumerateAffordancesBruteForce(
    const CostField& field, const BladeSpec& blade, double pod_width, double pod_height,
    const std::vector<validator::Strategy>& strategies, const AffordanceOptions& o) {
  CheckOptions(o);
  const int K = NumExtensions(blade, o);
  std::vector<io::Affordance> out;
  for (validator::Strategy strategy : strategies) {
    const StrategyDomain d = DomainOf(strategy, pod_width, pod_height);
    for (double y : LateralValues(d, o.lateral_step)) {
      for (double z : GridValues(d.z_min, d.z_max, o.height_step)) {
        for (double roll_deg : GridValues(d.roll_min_deg, d.roll_max_deg, o.roll_step_deg)) {
          std::vector<double> total(K);
          for (int k = 0; k < K; ++k) {
            const BladePlacement p =
                StraightPlacement(kRootX, y, z, roll_deg * kDegToRad, (k + 1) * o.extension_step);
            total[k] = validator::EvaluateCost(field, blade, p, strategy).total;
          }
          int best, lo, hi;
          if (!PickRun(total, &best, &lo, &hi)) continue;
          io::Affordance a;
          a.strategy = strategy;
          a.y = y;
          a.z = z;
          a.roll = roll_deg * kDegToRad;
          SetRun(total, best, lo, hi, o, &a);
          out.push_back(a);
        }
      }
    }
  }
  LabelModes(&out, o);
  return out;
}

int LabelModes(std::vector<io::Affordance>* affordances, const AffordanceOptions& o) {
  CheckOptions(o);
  std::vector<Eigen::Vector3d> tips;
  tips.reserve(affordances->size());
  for (const io::Affordance& a : *affordances) {
    tips.push_back(StraightPlacement(kRootX, a.y, a.z, a.roll, a.extension).TipInB());
  }
  const std::vector<int> labels = validator::Dbscan(tips, o.dbscan_eps, o.dbscan_min_points);
  for (size_t i = 0; i < labels.size(); ++i) (*affordances)[i].mode = labels[i];
  return validator::CountClusters(labels);
}

BladePlacement PlacementOf(const io::Affordance& line) {
  return StraightPlacement(kRootX, line.y, line.z, line.roll, line.extension);
}

std::vector<int> LinesByCost(const std::vector<io::Affordance>& affordances,
                             validator::Strategy strategy) {
  std::vector<int> lines;
  for (size_t i = 0; i < affordances.size(); ++i) {
    if (affordances[i].strategy == strategy) lines.push_back(static_cast<int>(i));
  }
  std::sort(lines.begin(), lines.end(), [&affordances](int a, int b) {
    const double ca = affordances[a].cost, cb = affordances[b].cost;
    return ca != cb ? ca < cb : a < b;
  });
  return lines;
}

}  // namespace stowsim::generator
