#pragma once
/// @file What an evaluation holds: the evaluated scenes, one row per method
/// with its per-scene metrics against reconstructed and true meshes, the
/// splits and the gallery (docs/metrics.md, docs/evaluating.md).
///
/// Plain data: eval/evaluate.h fills it from datasets and prediction files,
/// eval/report.h aggregates it with validator/metrics.h and draws it.
/// Frames: placements and meshes in the bin frame B; the camera follows
/// core/camera.h with X_BC the pose of camera C in B.
///
/// Tested in tests/eval/evaluate_test.cc and report_test.cc.

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/blade.h"
#include "core/camera.h"
#include "core/enum_names.h"
#include "core/geometry.h"
#include "validator/metrics.h"
#include "validator/static_cost.h"

namespace stowsim::eval {

/// Which meshes the cost was evaluated against.
enum class CostAgainst { kReconstructed = 0, kTrue = 1 };
constexpr int kNumCostAgainst = 2;
/// Their names (the reports' keys, `stowsim cost --against`, stowsim.cost's
/// `against`): Name(g), Parse<CostAgainst> (core/enum_names.h).
inline constexpr EnumName<CostAgainst> kCostAgainstNames[] = {
    {CostAgainst::kReconstructed, "reconstructed"}, {CostAgainst::kTrue, "true"}};
constexpr const auto& EnumNames(CostAgainst) { return kCostAgainstNames; }

/// Where a row's placements come from.
enum class RowKind {
  kProduction,  ///< built in: the episode's executed critical pose (K = 1)
  kOracle,      ///< built in: the episode's true affordance set
  kFile,        ///< the method's own prediction files
};
/// The names the built-in rows are shown under: Name(kind) (core/enum_names.h);
/// kFile has none (its rows take their method's name).
inline constexpr EnumName<RowKind> kRowKindNames[] = {{RowKind::kProduction, "Production"},
                                                      {RowKind::kOracle, "Oracle"}};
constexpr const auto& EnumNames(RowKind) { return kRowKindNames; }

/// The most top-K blades a gallery scene shows (best first).
constexpr int kGalleryBlades = 5;

/// One evaluated episode.
struct EvaluatedScene {
  int dataset = 0;  ///< index into Evaluation::datasets
  uint64_t episode = 0;
  std::string family;  ///< the dataset's scene family
  validator::Strategy strategy = validator::Strategy::kDirect;
  double gcu = 0;
  int items = 0;  ///< items in the scene
};

/// One row of the tables: a method (or a built-in row) and its per-scene metrics,
/// parallel to Evaluation::scenes, for each CostAgainst.
struct EvaluatedMethod {
  std::string name;
  int k = 0;           ///< top-K the method was asked for (Cov_K beyond it is not shown)
  int candidates = 0;  ///< candidates per scene it was asked for (0: none)
  std::string source;  ///< where the rows came from (files, or "built in: ...")
  std::array<std::vector<validator::SceneMetrics>, kNumCostAgainst> scenes;
  RowKind kind = RowKind::kFile;  ///< built-in row or prediction files
  /// What the row takes and gives, e.g. "RGB → pose" ("" = unknown).
  std::string inputs;
  /// Mean wall time of inference per scene as its files state it (ms; NaN =
  /// unknown, and for the built-in rows).
  double inference_ms = std::numeric_limits<double>::quiet_NaN();
  /// For a distilled student: its teacher's method name, as its files'
  /// `teacher` attribute gives it ("" = not a student, and for the built-in rows).
  std::string teacher;
  /// When the row gives blade occupancy (some file of it has
  /// `blade_occupancy`; else empty): per scene, parallel to Evaluation::scenes,
  /// the VoxelIoU of its occupancy with the episode's perception blade channel
  /// (O_blade of the executed critical pose, the VulcanVoxel training target).
  /// NaN for a scene whose dataset's file of the row has no occupancy (or
  /// which has no file of the row). An episode the file misses (allow_missing)
  /// counts as an empty occupancy.
  std::vector<double> iou_gt;
  /// When `teacher` names an evaluated row that gives blade occupancy and this
  /// row gives it too (else empty): per scene, the VoxelIoU of this row's
  /// occupancy with the teacher's; NaN where either has none for the scene.
  std::vector<double> iou_teacher;
};

/// A subset of the scenes with its own tables.
struct Split {
  std::string name;         ///< short id: "main", "high_clutter", "shifted", "challenging"
  std::string description;  ///< one sentence: which episodes
  std::vector<int> scenes;  ///< indices into Evaluation::scenes
  std::string note;         ///< e.g. why the split is empty
};

/// One blade drawn in the gallery.
struct GalleryBlade {
  BladePlacement placement;
  std::array<double, kNumCostAgainst> cost{};  ///< C_total (cm)
  std::optional<bool> replay_success;          ///< replay verdict, if supplied
};

/// One gallery scene: the observed view, the reconstruction, one method's top blades.
struct GalleryScene {
  std::string title;  ///< e.g. "data-default episode 3"
  validator::Strategy strategy = validator::Strategy::kDirect;
  double gcu = 0;
  cv::Mat rgb;  ///< CV_8UC3 BGR, the episode's observation
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  std::vector<TriangleMesh> reconstruction;  ///< fitted walls then objects, in B; may be empty
  int wall_meshes = 5;               ///< how many of `reconstruction` are walls (WallFace order)
  std::string method;                ///< whose blades these are
  std::vector<GalleryBlade> blades;  ///< best first (up to kGalleryBlades are drawn)
};

/// A two-sided 95 % interval; both NaN where there is none.
struct Interval {
  double low = std::numeric_limits<double>::quiet_NaN();
  double high = std::numeric_limits<double>::quiet_NaN();
};

/// The 95 % bootstrap intervals of one validator::MetricsSummary's statistics
/// (same names); NaN where the statistic is undefined in every resample.
struct SummaryIntervals {
  Interval c_avg, viol, sigma_tip_cm, modes, valid_fraction, replay_top1, replay_best_of_5;
  std::array<Interval, validator::kMaxCoverageK> cov;  ///< cov[k-1]: Cov_k
};

/// Per strategy and overall, as validator::MetricsTable.
struct TableIntervals {
  std::array<SummaryIntervals, validator::kNumStrategies> by_strategy;
  SummaryIntervals overall;
};

struct Evaluation {
  std::vector<std::string> datasets;  ///< the dataset directories
  std::vector<EvaluatedScene> scenes;
  std::vector<EvaluatedMethod> methods;
  std::vector<Split> splits;  ///< the first is the headline ("main")
  std::vector<GalleryScene> gallery;
  std::vector<std::string> notes;  ///< shown at the top of the report (e.g. missing episodes)
  BladeSpec blade;
  /// The bootstrap behind `intervals` (AddBootstrapIntervals): resamples (0:
  /// no intervals) and seed.
  int bootstrap = 0;
  uint64_t bootstrap_seed = 0;
  /// intervals[split][against][method], parallel to TabulateSplit's tables;
  /// empty without a bootstrap.
  std::vector<std::array<std::vector<TableIntervals>, kNumCostAgainst>> intervals;
};

/// The aggregate table of `method` on `split` against `against`. Throws
/// std::out_of_range for a method, split or scene index out of range.
validator::MetricsTable TabulateSplit(const Evaluation& evaluation, int method, int split,
                                      CostAgainst against);

/// Fills evaluation->intervals with 95 % percentile bootstrap intervals over
/// scenes: for each split and kind of mesh, `resamples` times the split's
/// scenes are drawn with replacement (internal::BootstrapIntervals; resample r
/// of split s against g from Rng::DeriveSeed(Rng::DeriveSeed(seed, s), g) and r)
/// and every row is tabulated on the same draw, so that rows compare on the
/// same resampled scenes. Per strategy a resample holds however many scenes of
/// it were drawn. Deterministic given the seed, whatever `threads` is.
/// resamples 0 clears the intervals.
void AddBootstrapIntervals(Evaluation* evaluation, int resamples, uint64_t seed, int threads);

/// The intervals of `method` on `split` against `against`; nullptr when the
/// evaluation has none (AddBootstrapIntervals with 0 resamples, or never).
const TableIntervals* IntervalsOf(const Evaluation& evaluation, int method, int split,
                                  CostAgainst against);

/// Intersection over union |a ∩ b| / |a ∪ b| of two occupancy grids (a voxel
/// is occupied where its value is non-zero); 1 when both are empty (they
/// agree exactly). Throws std::invalid_argument when the sizes differ.
double VoxelIoU(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b);

/// The occupancy agreement of one row on one split: the means of
/// EvaluatedMethod::iou_gt and ::iou_teacher over the split's scenes where
/// they are defined (not NaN), and over how many. A mean over no scene is NaN.
struct OccupancySummary {
  int gt_scenes = 0;
  double iou_gt = std::numeric_limits<double>::quiet_NaN();
  int teacher_scenes = 0;
  double iou_teacher = std::numeric_limits<double>::quiet_NaN();
};

/// The OccupancySummary of `method` on `split`. Throws std::out_of_range for a
/// method, split or scene index out of range.
OccupancySummary SummarizeOccupancy(const Evaluation& evaluation, int method, int split);

}  // namespace stowsim::eval
