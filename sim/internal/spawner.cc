#include "sim/internal/spawner.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/internal/item_library.h"

namespace stowsim::sim::internal {
namespace {

constexpr double kWallClearance = 0.004;
constexpr double kDropGap = 0.002;  // items start this far above their support

/// Grid resolution and the gap kept around each item's bounds (m). Dense
/// packing packs tighter: 1.5 mm still keeps neighbours' 1 mm collision
/// margins apart. Stowing leaves items behind the opening (front clearance)
/// and below the top; a densely stowed pod is filled closer to both.
struct Packing {
  double cell;
  double item_clearance;
  double front_clearance;
  double top_clearance;
};
constexpr Packing kRandomPacking{0.005, 0.003, 0.02, 0.015};
constexpr Packing kDensePacking{0.005, 0.0015, 0.01, 0.01};

/// Random packing's height map of the pod floor: the highest item top over
/// each cell.
class HeightMap {
 public:
  HeightMap(double depth, double width, double cell)
      : cell_(cell),
        nx_(static_cast<int>(std::ceil(depth / cell))),
        ny_(static_cast<int>(std::ceil(width / cell))),
        y0_(-width / 2),
        h_(static_cast<size_t>(nx_) * ny_, 0.0) {}

  /// Highest value over the footprint [x0, x1] x [y0, y1].
  double Max(double x0, double x1, double y0, double y1) const {
    double m = 0;
    ForCells(x0, x1, y0, y1, [&](size_t c) { m = std::max(m, h_[c]); });
    return m;
  }
  void Raise(double x0, double x1, double y0, double y1, double z) {
    ForCells(x0, x1, y0, y1, [&](size_t c) { h_[c] = std::max(h_[c], z); });
  }

 private:
  template <typename F>
  void ForCells(double x0, double x1, double y0, double y1, F f) const {
    const int i0 = std::max(0, static_cast<int>(std::floor(x0 / cell_)));
    const int i1 = std::min(nx_ - 1, static_cast<int>(std::floor(x1 / cell_)));
    const int j0 = std::max(0, static_cast<int>(std::floor((y0 - y0_) / cell_)));
    const int j1 = std::min(ny_ - 1, static_cast<int>(std::floor((y1 - y0_) / cell_)));
    for (int i = i0; i <= i1; ++i) {
      for (int j = j0; j <= j1; ++j) f(static_cast<size_t>(i) * ny_ + j);
    }
  }

  double cell_;
  int nx_, ny_;
  double y0_;
  std::vector<double> h_;
};

const ItemFamily& PickFamily(const std::vector<ItemFamily>& families, Rng& rng) {
  double total = 0;
  for (const auto& f : families) total += f.weight;
  double r = rng.Uniform() * total;
  for (const auto& f : families) {
    if (r < f.weight) return f;
    r -= f.weight;
  }
  return families.back();
}

/// Tips the item over onto a side: about x or y, either way up.
Eigen::Matrix3d LyingRotation(Rng& rng) {
  const Eigen::Vector3d axis =
      rng.Bernoulli(0.5) ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return Eigen::AngleAxisd(rng.Bernoulli(0.5) ? M_PI / 2 : -M_PI / 2, axis).toRotationMatrix();
}

/// The spawn rotations to try, best first: the drawn one, then (dense packing
/// only, when the drawn one does not fit) the same item turned a quarter about
/// z and, for families that may lie or stand, the other of lying and standing.
std::vector<Eigen::Matrix3d> SpawnRotations(const ItemFamily& family, bool alternatives, Rng& rng) {
  bool lying = family.orientation == Orientation::kLying;
  if (family.orientation == Orientation::kAny) lying = rng.Bernoulli(0.5);
  // Drawn only when it may be used, so that families that never lie draw
  // nothing for it.
  const bool may_lie = lying || (alternatives && family.orientation == Orientation::kAny);
  const Eigen::Matrix3d lie = may_lie ? LyingRotation(rng) : Eigen::Matrix3d::Identity();
  double yaw = rng.Uniform(-family.yaw_deg, family.yaw_deg) * M_PI / 180.0;
  if (family.quarter_turns && rng.Bernoulli(0.5)) yaw += M_PI / 2;
  // Leaning: tilted sideways (about the insertion axis x) against a neighbour
  // or a wall; the settle lets it come to rest there.
  double lean = 0;
  if (family.lean_fraction > 0 && rng.Bernoulli(family.lean_fraction)) {
    lean = rng.Uniform(family.lean_deg.first, family.lean_deg.second) * M_PI / 180.0;
    if (rng.Bernoulli(0.5)) lean = -lean;
  }
  const auto rotation = [&](bool lying_now, double yaw_now) -> Eigen::Matrix3d {
    const Eigen::Matrix3d base = lying_now ? lie : Eigen::Matrix3d::Identity();
    return Eigen::AngleAxisd(lean, Eigen::Vector3d::UnitX()).toRotationMatrix() *
           Eigen::AngleAxisd(yaw_now, Eigen::Vector3d::UnitZ()).toRotationMatrix() * base;
  };
  std::vector<Eigen::Matrix3d> out{rotation(lying, yaw)};
  if (!alternatives) return out;
  out.push_back(rotation(lying, yaw + M_PI / 2));
  if (family.orientation == Orientation::kAny) {
    out.push_back(rotation(!lying, yaw));
    out.push_back(rotation(!lying, yaw + M_PI / 2));
  }
  return out;
}

/// Where one rotated item may go: its clearance-padded bounds about its origin
/// and the range of origins (x, y) whose footprint lies inside the nominal walls.
struct Footprint {
  Eigen::Vector3d lo, hi;
  double x_min, x_max, y_min, y_max;
  double top_max;  ///< highest the box's top may reach
  bool Empty() const { return x_min > x_max || y_min > y_max; }
};

Footprint FootprintOf(const SceneItem& item, const Eigen::Matrix3d& R, const PodGeometry& pod,
                      const Packing& packing) {
  const double clearance = packing.item_clearance;
  Eigen::AlignedBox3d box;
  for (const auto& v : item.mesh_I.vertices) box.extend(R * v);
  Footprint f;
  f.lo = box.min() - Eigen::Vector3d(clearance, clearance, 0);
  f.hi = box.max() + Eigen::Vector3d(clearance, clearance, 0);
  // Slender items standing near the opening would topple out over the lip.
  const double item_height = f.hi.z() - f.lo.z();
  const bool slender = (f.hi.x() - f.lo.x()) < 0.6 * item_height;
  const double front = slender
                           ? std::max(packing.front_clearance, 0.45 * item_height - pod.lip_height)
                           : packing.front_clearance;
  f.x_min = front - f.lo.x();
  f.x_max = pod.depth - kWallClearance - f.hi.x();
  f.y_min = -pod.width / 2 + kWallClearance - f.lo.y();
  f.y_max = pod.width / 2 - kWallClearance - f.hi.y();
  f.top_max = pod.height - packing.top_clearance;
  return f;
}

/// A candidate origin (x, y) with the height its footprint rests on.
struct Spot {
  double x = 0, y = 0, base = 0, score = 0;
};

/// True when the item's box at `spot` stays below the top and clear of the
/// fabric walls' inward bulges.
bool ClearOfWalls(const Footprint& f, const Spot& s, const PodGeometry& pod,
                  const std::array<BulgeField, kNumWallFaces>& bulges) {
  const double fx0 = s.x + f.lo.x(), fx1 = s.x + f.hi.x();
  const double fy0 = s.y + f.lo.y(), fy1 = s.y + f.hi.y();
  const double top = s.base + (f.hi.z() - f.lo.z());
  if (top > f.top_max) return false;
  // Inward bulges of the fabric walls narrow the space they hang over.
  const double v0 = s.base / pod.height, v1 = top / pod.height;
  const double u0 = fx0 / pod.depth, u1 = fx1 / pod.depth;
  const auto bulge = [&](WallFace face, double a0, double a1, double b0, double b1) {
    return bulges[static_cast<int>(face)].MaxIntrusion(a0, a1, b0, b1) + kWallClearance;
  };
  if (fy1 > pod.width / 2 - bulge(WallFace::kLeft, u0, u1, v0, v1)) return false;
  if (fy0 < -pod.width / 2 + bulge(WallFace::kRight, u0, u1, v0, v1)) return false;
  const double w0 = (fy0 + pod.width / 2) / pod.width, w1 = (fy1 + pod.width / 2) / pod.width;
  if (fx1 > pod.depth - bulge(WallFace::kBack, w0, w1, v0, v1)) return false;
  if (top > pod.height - bulge(WallFace::kTop, u0, u1, w0, w1)) return false;
  return true;
}

/// Random packing: the lowest of 24 random origins that fits.
bool RandomSpot(const Footprint& f, const HeightMap& heights, const PodGeometry& pod,
                const std::array<BulgeField, kNumWallFaces>& bulges, Rng& rng, Spot* best) {
  best->score = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 24; ++k) {
    Spot s{rng.Uniform(f.x_min, f.x_max), rng.Uniform(f.y_min, f.y_max), 0, 0};
    s.base = heights.Max(s.x + f.lo.x(), s.x + f.hi.x(), s.y + f.lo.y(), s.y + f.hi.y()) + kDropGap;
    s.score = s.base;
    if (s.score < best->score && ClearOfWalls(f, s, pod, bulges)) *best = s;
  }
  return std::isfinite(best->score);
}

/// The pod's interior as occupied / free cells (x rows, y columns, z layers),
/// with prefix sums over z per column, so that a column's layer range is
/// counted in O(1).
class OccupancyGrid {
 public:
  OccupancyGrid(const PodGeometry& pod, double cell)
      : cell_(cell),
        nx_(static_cast<int>(std::ceil(pod.depth / cell))),
        ny_(static_cast<int>(std::ceil(pod.width / cell))),
        nz_(static_cast<int>(std::ceil(pod.height / cell))),
        y0_(-pod.width / 2),
        occupied_(static_cast<size_t>(nx_) * ny_ * nz_, 0),
        column_sum_(static_cast<size_t>(nx_) * ny_ * (nz_ + 1), 0) {}

  double cell() const { return cell_; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nz() const { return nz_; }
  double y0() const { return y0_; }

  /// Occupied cells in the box [i0, i1] x [j0, j1] x [k0, k1] (inclusive).
  int Count(int i0, int i1, int j0, int j1, int k0, int k1) const {
    int total = 0;
    for (int i = i0; i <= i1; ++i) {
      for (int j = j0; j <= j1; ++j) {
        const int* z = &column_sum_[(static_cast<size_t>(i) * ny_ + j) * (nz_ + 1)];
        total += z[k1 + 1] - z[k0];
      }
    }
    return total;
  }
  /// Whether column (i, j) has no occupied cell in layers [k0, k1].
  bool ColumnFree(int i, int j, int k0, int k1) const {
    const int* z = &column_sum_[(static_cast<size_t>(i) * ny_ + j) * (nz_ + 1)];
    return z[k1 + 1] == z[k0];
  }
  /// Marks the box occupied and updates its columns' prefix sums.
  void Fill(int i0, int i1, int j0, int j1, int k0, int k1) {
    for (int i = std::max(0, i0); i <= std::min(nx_ - 1, i1); ++i) {
      for (int j = std::max(0, j0); j <= std::min(ny_ - 1, j1); ++j) {
        for (int k = std::max(0, k0); k <= std::min(nz_ - 1, k1); ++k) {
          occupied_[(static_cast<size_t>(i) * ny_ + j) * nz_ + k] = 1;
        }
        const size_t column = static_cast<size_t>(i) * ny_ + j;
        int* z = &column_sum_[column * (nz_ + 1)];
        for (int k = std::max(0, k0); k < nz_; ++k) z[k + 1] = z[k] + occupied_[column * nz_ + k];
      }
    }
  }

 private:
  double cell_;
  int nx_, ny_, nz_;
  double y0_;
  std::vector<uint8_t> occupied_;
  std::vector<int> column_sum_;  // per column (x, y): prefix sums over z
};

/// The cells one item's padded box covers at a grid origin.
struct CellBox {
  int i0, j0, k0, cx, cy, cz;
};

/// Dense packing: the lowest free box on `grid` whose base rests on the floor
/// or at least half on the items below (`support`: the items alone, without
/// the kept gaps), so items also fill the room under overhangs; then the
/// deepest, then the most lateral. Levels are the floor and the tops of the
/// items placed so far.
bool DenseSpot(const Footprint& f, const OccupancyGrid& grid, const OccupancyGrid& support,
               const std::vector<int>& levels, const PodGeometry& pod,
               const std::array<BulgeField, kNumWallFaces>& bulges, Spot* best, CellBox* cells) {
  const double cell = grid.cell();
  // Cells whose centres the padded box covers: the box may reach up to half a
  // cell into its neighbour's cells, which the two clearances keep apart.
  const int cx = std::max(1, static_cast<int>(std::lround((f.hi.x() - f.lo.x()) / cell)));
  const int cy = std::max(1, static_cast<int>(std::lround((f.hi.y() - f.lo.y()) / cell)));
  const int cz = static_cast<int>(std::ceil((f.hi.z() - f.lo.z() + kDropGap) / cell));
  const int k_top = static_cast<int>(std::floor(f.top_max / cell));
  const int i0 = std::max(0, static_cast<int>(std::ceil((f.x_min + f.lo.x()) / cell - 1e-9)));
  const int i1 =
      std::min(grid.nx() - cx, static_cast<int>(std::floor((f.x_max + f.lo.x()) / cell + 1e-9)));
  const int j0 =
      std::max(0, static_cast<int>(std::ceil((f.y_min + f.lo.y() - grid.y0()) / cell - 1e-9)));
  const int j1 = std::min(
      grid.ny() - cy, static_cast<int>(std::floor((f.y_max + f.lo.y() - grid.y0()) / cell + 1e-9)));
  struct Candidate {
    double score;
    CellBox box;
  };
  // Levels ascend and a level's scores stay below the next level's (k * cell
  // dominates), so the levels are searched in turn: the candidates whose
  // scores are below the next level's lowest are final in score order.
  std::vector<Candidate> candidates;
  std::vector<int> run_x, run_y;  // free-column runs (per level, reused)
  for (size_t level = 0; level < levels.size(); ++level) {
    const int k = levels[level];
    const double next_lowest = level + 1 < levels.size() ? levels[level + 1] * cell
                                                         : std::numeric_limits<double>::infinity();
    // A level the box does not fit under the top adds no candidate. A box
    // at (i, j) is free when its cx x cy columns are free over its cz layers:
    // runs of free columns along x, then runs of those along y, give every
    // (i, j) in O(1) (the candidates and their order as a Count per box).
    const int ni = i1 - i0 + cx, nj = j1 - j0 + cy;  // columns i0 .. i1 + cx - 1, j0 ..
    const bool fits = k + cz <= k_top && i1 >= i0 && j1 >= j0;
    if (fits) {
      run_x.assign(static_cast<size_t>(ni) * nj, 0);
      for (int a = ni - 1; a >= 0; --a) {
        for (int b = 0; b < nj; ++b) {
          if (!grid.ColumnFree(i0 + a, j0 + b, k, k + cz - 1)) continue;
          run_x[a * nj + b] = 1 + (a + 1 < ni ? run_x[(a + 1) * nj + b] : 0);
        }
      }
      run_y.assign(nj + 1, 0);
    }
    for (int i = i0; fits && i <= i1; ++i) {
      const int a = i - i0;
      for (int b = nj - 1; b >= 0; --b) run_y[b] = run_x[a * nj + b] >= cx ? 1 + run_y[b + 1] : 0;
      for (int j = j0; j <= j1; ++j) {
        if (run_y[j - j0] < cy) continue;  // the box [i, i + cx) x [j, j + cy) meets an item
        if (k > 0 && 2 * support.Count(i, i + cx - 1, j, j + cy - 1, k - 1, k - 1) < cx * cy) {
          continue;
        }
        const double y = grid.y0() + (j + 0.5 * cy) * cell;
        candidates.push_back(
            {k * cell + 1e-3 * (pod.depth - i * cell) + 1e-4 * (pod.width / 2 - std::abs(y)),
             {i, j, k, cx, cy, cz}});
      }
    }
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const Candidate& a, const Candidate& b) { return a.score < b.score; });
    size_t decided = 0;
    for (; decided < candidates.size() && candidates[decided].score < next_lowest; ++decided) {
      const Candidate& c = candidates[decided];
      const Spot s{c.box.i0 * cell - f.lo.x(), grid.y0() + c.box.j0 * cell - f.lo.y(),
                   c.box.k0 * cell + kDropGap, c.score};
      if (ClearOfWalls(f, s, pod, bulges)) {
        *best = s;
        *cells = c.box;
        return true;
      }
    }
    candidates.erase(candidates.begin(), candidates.begin() + static_cast<long>(decided));
  }
  return false;
}

}  // namespace

int GapCount(const SceneConfig& config, Rng& rng) {
  if (config.packing != "dense" || config.gap_count.second == 0) return 0;
  if (config.gap_probability < 1 && !rng.Bernoulli(config.gap_probability)) return 0;
  return static_cast<int>(rng.UniformInt(config.gap_count.first, config.gap_count.second));
}

std::vector<SceneItem> SpawnItems(const SceneConfig& config, const PodGeometry& pod,
                                  const std::array<BulgeField, kNumWallFaces>& bulges, int gaps,
                                  Rng& rng) {
  const int target = static_cast<int>(rng.UniformInt(config.count.first, config.count.second));
  const bool dense = config.packing == "dense";
  const Packing packing = dense ? kDensePacking : kRandomPacking;
  HeightMap heights(pod.depth, pod.width, packing.cell);
  std::vector<SceneItem> items;
  struct Drawn {
    SceneItem item;
    std::vector<Eigen::Matrix3d> rotations;
  };
  const auto draw = [&]() {
    const ItemFamily& family = PickFamily(config.families, rng);
    const UnitMesh& unit = GetUnitMesh(family.mesh_path);
    Drawn d;
    SceneItem& item = d.item;
    item.family = family.name;
    item.mesh_path = family.mesh_path;
    item.scale = Eigen::Vector3d(rng.Uniform(family.size_x.first, family.size_x.second),
                                 rng.Uniform(family.size_y.first, family.size_y.second),
                                 rng.Uniform(family.size_z.first, family.size_z.second));
    item.mass = rng.Uniform(family.mass.first, family.mass.second);
    item.friction = rng.Uniform(family.friction.first, family.friction.second);
    item.color = Eigen::Vector3f(static_cast<float>(rng.Uniform(0.15, 0.95)),
                                 static_cast<float>(rng.Uniform(0.15, 0.95)),
                                 static_cast<float>(rng.Uniform(0.15, 0.95)));
    item.mesh_I = unit.mesh.Scaled(item.scale);
    item.volume = unit.volume * item.scale.prod();
    item.X_BI = Eigen::Isometry3d::Identity();
    d.rotations = SpawnRotations(family, dense, rng);
    return d;
  };
  const auto place = [&](Drawn d, const Footprint& f, const Spot& s, const Eigen::Matrix3d& R) {
    d.item.X_BI.linear() = R;
    d.item.X_BI.translation() = Eigen::Vector3d(s.x, s.y, s.base - f.lo.z());
    heights.Raise(s.x + f.lo.x(), s.x + f.hi.x(), s.y + f.lo.y(), s.y + f.hi.y(),
                  s.base + (f.hi.z() - f.lo.z()));
    items.push_back(std::move(d.item));
  };

  if (!dense) {
    // Items placed as drawn; the pod counts as full after 12 misfits.
    int failures = 0;
    while (static_cast<int>(items.size()) < target && failures < 12) {
      Drawn d = draw();
      const Eigen::Matrix3d R = d.rotations.front();
      const Footprint f = FootprintOf(d.item, R, pod, packing);
      Spot s;
      if (f.Empty() || !RandomSpot(f, heights, pod, bulges, rng, &s)) {
        ++failures;
        continue;
      }
      place(std::move(d), f, s, R);
    }
    return items;
  }
  // Dense packing draws a pool of twice the target and places the largest
  // first (first-fit decreasing), each in the lowest spot of the first of its
  // rotations that has one.
  std::vector<Drawn> pool;
  for (int k = 0; k < 2 * target; ++k) pool.push_back(draw());
  std::stable_sort(pool.begin(), pool.end(),
                   [](const Drawn& a, const Drawn& b) { return a.item.volume > b.item.volume; });
  // Gaps kept free of items up to a height, through the whole depth: the
  // space stowers leave between stacks (one flush with a side wall is a free
  // corner). Items may bridge a gap above that height.
  OccupancyGrid grid(pod, packing.cell), support(pod, packing.cell);
  for (int g = 0; g < gaps; ++g) {
    const double width = rng.Uniform(config.gap_width.first, config.gap_width.second);
    // gap_wall_fraction of them flush with a side wall (a free corner), the
    // rest between items, at least kGapWallOffset off the walls.
    constexpr double kGapWallOffset = 0.04;
    const double where = rng.Uniform();
    const double f = config.gap_wall_fraction;
    const double y = where < f / 2 ? -pod.width / 2
                     : where < f   ? pod.width / 2 - width
                                   : rng.Uniform(-pod.width / 2 + kGapWallOffset,
                                                 std::max(-pod.width / 2 + kGapWallOffset,
                                                          pod.width / 2 - kGapWallOffset - width));
    const double height = rng.Uniform(config.gap_height.first, config.gap_height.second);
    const double cell = packing.cell;
    grid.Fill(0, grid.nx() - 1, static_cast<int>(std::floor((y + pod.width / 2) / cell)),
              static_cast<int>(std::ceil((y + width + pod.width / 2) / cell)) - 1, 0,
              static_cast<int>(std::ceil(height / cell)) - 1);
  }
  std::vector<int> levels{0};
  for (Drawn& d : pool) {
    if (static_cast<int>(items.size()) >= target) break;
    for (const Eigen::Matrix3d& R : d.rotations) {
      const Footprint f = FootprintOf(d.item, R, pod, packing);
      Spot s;
      CellBox c{};
      if (f.Empty() || !DenseSpot(f, grid, support, levels, pod, bulges, &s, &c)) continue;
      grid.Fill(c.i0, c.i0 + c.cx - 1, c.j0, c.j0 + c.cy - 1, c.k0, c.k0 + c.cz - 1);
      support.Fill(c.i0, c.i0 + c.cx - 1, c.j0, c.j0 + c.cy - 1, c.k0, c.k0 + c.cz - 1);
      const int top = c.k0 + c.cz;
      if (std::find(levels.begin(), levels.end(), top) == levels.end()) {
        levels.insert(std::upper_bound(levels.begin(), levels.end(), top), top);
      }
      place(std::move(d), f, s, R);
      break;
    }
  }
  return items;
}

}  // namespace stowsim::sim::internal
