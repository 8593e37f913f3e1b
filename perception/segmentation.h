#pragma once
/// @file Instance masks from outside the renderer, and a seedable mask-noise
/// model to measure how perception copes with an imperfect segmenter.
///
/// Mask ids follow core/pod_geometry.h: 0 background, 1..5 wall faces (left,
/// right, top, bottom, back), 6 the lip, 10 + k object k; 7..9 are unused.

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include <Eigen/Geometry>

#include "core/camera.h"
#include "core/option_checks.h"
#include "core/pod_geometry.h"

namespace stowsim::perception {

/// Reads a user-supplied instance mask: an 8-bit single-channel PNG of
/// k.width x k.height pixels in the id convention above. Throws InputError
/// naming the file when it cannot be read, is not 8-bit single-channel, has the
/// wrong size, or holds an id in 7..9.
cv::Mat LoadMaskImage(const std::string& path, const CameraIntrinsics& k);

/// Parameters of ApplyMaskNoise(). All zero: the mask comes back unchanged.
struct MaskNoise {
  /// [px] each object's boundary moves by 1..boundary_px pixels (uniform),
  /// outward (dilation) or inward (erosion) with equal chance per object. >= 0.
  int boundary_px = 0;
  /// Chance that an object is merged into a touching neighbour object
  /// (4-connected), which then carries both. In [0, 1].
  double merge_probability = 0;
  /// Chance that an object is split in two along a random line through its
  /// centroid; the second part gets the smallest free id >= 10. In [0, 1].
  double split_probability = 0;
};

/// The rules the fields of `noise` break (NaN fails every rule), e.g.
/// "boundary_px = -1, must be in [0, 64]"; none for valid parameters.
OptionChecks CheckMaskNoise(const MaskNoise& noise);

/// A perturbed copy of `mask` (CV_8UC1). Only objects (ids >= 10) are
/// perturbed: merges and splits happen between objects only, and a pixel
/// changes only when it belongs to an object before or after; a pixel farther
/// than boundary_px from every object boundary keeps its id. Stages, in order:
/// merge, split, boundary; each draws from its own stream derived from `seed`,
/// objects in increasing id order, so the same input and seed give the same
/// output. An eroded pixel takes the id of the nearest pixel outside its
/// object; a dilated object claims pixels of walls, the lip, the background
/// and eroding objects (not of other dilating objects; the nearer wins).
/// Splits are skipped when no id <= 255 is free. Throws std::invalid_argument
/// when the mask is not CV_8UC1 or CheckMaskNoise(noise) finds a violation.
cv::Mat ApplyMaskNoise(const cv::Mat& mask, const MaskNoise& noise, uint64_t seed);

/// A copy of `mask` in which every wall pixel (ids 1..5) within `guard_px`
/// pixels (Euclidean) of an object pixel (id >= 10) is set to background (0).
/// Segmentation errors concentrate along object outlines; dropping the wall
/// labels there keeps object points out of the wall fit (FitWalls) at the cost
/// of a thin band of wall points. guard_px = 0 returns a copy. Throws
/// std::invalid_argument when the mask is not CV_8UC1 or guard_px is outside [0, 64].
cv::Mat GuardWallBoundaries(const cv::Mat& mask, int guard_px);

/// How SegmentByGeometry labels a view.
struct GeometrySegmentation {
  /// m: a point this close to a wall face's nominal plane, or beyond it, is
  /// that wall (fabric walls bulge in by about this much).
  double wall_band = 0.02;
  /// m: neighbouring object pixels whose depths differ by less are one object.
  double depth_step = 0.008;
  int min_pixels = 30;  ///< smaller components are left background (0)
};

/// An instance mask from the depth alone, for a view that comes without one
/// (`stowsim predict --rgbd`): the point of each pixel with a return, p_B =
/// X_BC * (depth * K^-1 [u, v, 1]), is the lip when it lies in the lip's box
/// (PodGeometry::LipMesh, widened by wall_band), else the nearest wall face whose
/// nominal plane it lies within wall_band of (or beyond), else, inside the pod's
/// opening, an object pixel. Object pixels are grouped into 4-connected
/// components of neighbours whose depths differ by less than depth_step;
/// components of at least min_pixels get ids 10, 11, ... by decreasing size
/// (ties: the first pixel in row order), at most 246 of them; the rest is 0.
/// Touching items of similar depth come out as one object: a cruder mask
/// than a segmenter's, documented in docs/predictions.md. `depth` is CV_32FC1 of
/// k.width x k.height (0 = no return); throws std::invalid_argument otherwise.
cv::Mat SegmentByGeometry(const cv::Mat& depth, const CameraIntrinsics& k,
                          const Eigen::Isometry3d& X_BC, const PodGeometry& pod,
                          const GeometrySegmentation& options = {});

}  // namespace stowsim::perception
