#pragma once
/// @file The evaluation report: per-scene metrics of every method on every
/// split, against reconstructed and true meshes, written as one self-contained
/// HTML page plus Markdown, JSON and CSV (docs/metrics.md, docs/evaluating.md).
///
/// The input is an Evaluation (eval/evaluation.h; eval/evaluate.h fills it
/// from datasets and prediction files); this file aggregates with
/// validator/metrics.h and draws. Frames: placements and meshes in the bin
/// frame B; the camera follows core/camera.h with X_BC the pose of camera C in B.

#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/blade.h"
#include "core/camera.h"
#include "eval/evaluation.h"

namespace stowsim::eval {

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
/// atomically. When some row gives blade occupancy (EvaluatedMethod::iou_gt),
/// the first three also hold the Distillation table (docs/metrics.md) after
/// the Methods table; otherwise they are as without occupancy. The gallery's second picture renders
/// the reconstruction with sim::Renderer (OSMesa) from the observation camera and draws the voxels
/// (core/voxel_grid.h) the blades occupy as green dots; without an OSMesa
/// context that picture is left out and the page says so.
ReportFiles WriteReport(const Evaluation& evaluation, const std::string& out_dir);

/// The blade plate's 8 corners projected into the image (pixels,
/// CameraIntrinsics::Project); false if any corner is behind the camera.
bool ProjectPlate(const BladeSpec& blade, const BladePlacement& placement,
                  const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& X_BC,
                  std::vector<cv::Point2f>* corners);

}  // namespace stowsim::eval
