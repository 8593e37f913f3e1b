#pragma once
/// @file The evaluation report: per-scene metrics of every method on every
/// split, against reconstructed and true meshes, written as one self-contained
/// HTML page plus Markdown, JSON and CSV (docs/metrics.md, docs/evaluating.md).
///
/// The inputs are plain data (generator/evaluate.h fills them from datasets and
/// prediction files); this file aggregates with validator/metrics.h and draws.
/// Frames: placements and meshes in the bin frame B; the camera follows
/// core/camera.h with X_BC the pose of camera C in B.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/blade.h"
#include "core/camera.h"
#include "core/geometry.h"
#include "validator/metrics.h"

namespace stowsim::validator {

/// Which meshes the cost was evaluated against.
enum class CostAgainst { kReconstructed = 0, kTrue = 1 };
constexpr int kNumCostAgainst = 2;
/// "reconstructed" or "true".
const char* CostAgainstName(CostAgainst g);

/// One evaluated episode.
struct EvaluatedScene {
  int dataset = 0;  ///< index into Evaluation::datasets
  uint64_t episode = 0;
  std::string family;  ///< the dataset's scene family
  Strategy strategy = Strategy::kDirect;
  double gcu = 0;
};

/// One row of the tables: a method (or a built-in row) and its per-scene metrics,
/// parallel to Evaluation::scenes, for each CostAgainst.
struct EvaluatedMethod {
  std::string name;
  int k = 0;           ///< top-K the method was asked for (Cov_K beyond it is not shown)
  int candidates = 0;  ///< candidates per scene it was asked for (0: none)
  std::string source;  ///< where the rows came from (files, or "built in: ...")
  std::array<std::vector<SceneMetrics>, kNumCostAgainst> scenes;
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
  Strategy strategy = Strategy::kDirect;
  double gcu = 0;
  cv::Mat rgb;  ///< CV_8UC3 BGR, the episode's observation
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  std::vector<TriangleMesh> reconstruction;  ///< fitted walls then objects, in B; may be empty
  int wall_meshes = 5;               ///< how many of `reconstruction` are walls (WallFace order)
  std::string method;                ///< whose blades these are
  std::vector<GalleryBlade> blades;  ///< best first (up to 5 are drawn)
};

struct Evaluation {
  std::vector<std::string> datasets;  ///< the dataset directories
  std::vector<EvaluatedScene> scenes;
  std::vector<EvaluatedMethod> methods;
  std::vector<Split> splits;  ///< the first is the headline ("main")
  std::vector<GalleryScene> gallery;
  std::vector<std::string> notes;  ///< shown at the top of the report (e.g. missing episodes)
  BladeSpec blade;
};

/// The aggregate table of `method` on `split` against `against`.
MetricsTable TabulateSplit(const Evaluation& evaluation, int method, int split,
                           CostAgainst against);

/// The main table as fixed-width text (what `stowsim evaluate` prints): rows
/// methods, columns C_avg / Viol / Cov_5 per strategy and overall.
std::string FormatMainTableText(const Evaluation& evaluation, int split, CostAgainst against);

/// The paths WriteReport wrote, inside the output directory.
struct ReportFiles {
  std::string index_html, tables_md, metrics_json, main_csv, multimodal_csv, cov_k_csv;
};

/// Writes report/index.html (self-contained: inline SVG charts, PNG images as
/// base64 data URIs, no external URL), tables.md, metrics.json, main.csv,
/// multimodal.csv and cov_k.csv into `out_dir` (created if missing), each file
/// atomically. The gallery's second picture renders the reconstruction with
/// sim::Renderer (OSMesa) from the observation camera and draws the voxels
/// (core/voxel_grid.h) the blades occupy as green dots; without an OSMesa
/// context that picture is left out and the page says so.
ReportFiles WriteReport(const Evaluation& evaluation, const std::string& out_dir);

/// The blade plate's 8 corners projected into the image (pixels); false if any
/// corner is behind the camera.
bool ProjectPlate(const BladeSpec& blade, const BladePlacement& placement,
                  const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& X_BC,
                  std::vector<cv::Point2f>* corners);

}  // namespace stowsim::validator
